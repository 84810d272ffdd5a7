#include "response_table.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace fem
{
namespace
{
std::vector<std::string> split_csv(const std::string &line)
{
  std::vector<std::string> fields;
  std::stringstream        ss(line);
  std::string              field;
  while (std::getline(ss, field, ','))
    {
      const auto b = field.find_first_not_of(" \t\r");
      const auto e = field.find_last_not_of(" \t\r");
      fields.push_back(b == std::string::npos ? std::string() : field.substr(b, e - b + 1));
    }
  return fields;
}

/// Index i with x[i] <= v <= x[i+1] and the weight of x[i+1]; clamped outside.
void locate(const std::vector<double> &x, const double v, std::size_t &i, double &w, double &dw_dv)
{
  if (x.size() == 1 || v <= x.front())
    {
      i     = 0;
      w     = 0.;
      dw_dv = 0.;
      return;
    }
  if (v >= x.back())
    {
      i     = x.size() - 2;
      w     = 1.;
      dw_dv = 0.;
      return;
    }
  i     = std::upper_bound(x.begin(), x.end(), v) - x.begin() - 1;
  dw_dv = 1. / (x[i + 1] - x[i]);
  w     = (v - x[i]) * dw_dv;
}
} // namespace

ResponseTable::ResponseTable(const std::vector<Row> &rows)
{
  if (rows.empty())
    throw std::invalid_argument("response table has no rows");
  for (const Row &row : rows)
    {
      p_.push_back(row.p_Pa);
      r_.push_back(row.q_over_p);
    }
  for (auto *v : {&p_, &r_})
    {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
  if (rows.size() != p_.size() * r_.size())
    throw std::invalid_argument(
        "response table rows do not form a complete (p_Pa, q_over_p) grid: " +
        std::to_string(rows.size()) + " rows for " + std::to_string(p_.size()) + " pressures x " +
        std::to_string(r_.size()) + " stress ratios");
  values_.assign(rows.size(), Values{});
  std::vector<bool> seen(rows.size(), false);
  const double      deg = M_PI / 180.;
  for (const Row &row : rows)
    {
      const std::size_t i = std::lower_bound(p_.begin(), p_.end(), row.p_Pa) - p_.begin();
      const std::size_t j = std::lower_bound(r_.begin(), r_.end(), row.q_over_p) - r_.begin();
      const std::size_t k = i * r_.size() + j;
      if (seen[k])
        throw std::invalid_argument(
            "response table has two rows for p_Pa = " + std::to_string(row.p_Pa) +
            ", q_over_p = " + std::to_string(row.q_over_p));
      seen[k] = true;
      if (!(row.E_Pa > 0.) || !(std::abs(row.nu) < 1.))
        throw std::invalid_argument("response table row at p_Pa = " + std::to_string(row.p_Pa) +
                                    ", q_over_p = " + std::to_string(row.q_over_p) +
                                    " needs E_Pa > 0 and |nu| < 1");
      values_[k] = {{row.E_Pa, row.nu, row.alpha, row.phi_deg * deg, row.psi_deg * deg, row.h_Pa}};
    }
}

ResponseTable ResponseTable::read(const std::string &filename)
{
  std::ifstream in(filename);
  if (!in)
    throw std::runtime_error("cannot open response table '" + filename + "'");
  static const std::array<std::string, 8> required = {
      {"p_Pa", "q_over_p", "E_Pa", "nu", "alpha", "phi_deg", "psi_deg", "h_Pa"}};
  std::array<std::size_t, 8> column{};
  bool                       have_header = false;
  std::vector<Row>           rows;
  std::string                line;
  unsigned int               line_no = 0;
  while (std::getline(in, line))
    {
      ++line_no;
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#')
        continue;
      const auto fields = split_csv(line);
      const auto where  = filename + ":" + std::to_string(line_no) + ": ";
      if (!have_header)
        {
          for (std::size_t c = 0; c < required.size(); ++c)
            {
              const auto it = std::find(fields.begin(), fields.end(), required[c]);
              if (it == fields.end())
                throw std::runtime_error(where + "header lacks the column '" + required[c] + "'");
              column[c] = it - fields.begin();
            }
          have_header = true;
          continue;
        }
      std::array<double, 8> v{};
      for (std::size_t c = 0; c < required.size(); ++c)
        {
          if (column[c] >= fields.size())
            throw std::runtime_error(where + "missing value for column '" + required[c] + "'");
          try
            {
              std::size_t used = 0;
              v[c]             = std::stod(fields[column[c]], &used);
              if (used != fields[column[c]].size())
                throw std::invalid_argument("trailing characters");
            }
          catch (const std::exception &)
            {
              throw std::runtime_error(where + "column '" + required[c] + "' holds '" +
                                       fields[column[c]] + "', not a number");
            }
        }
      rows.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
    }
  if (!have_header)
    throw std::runtime_error("response table '" + filename + "' has no header line");
  try
    {
      return ResponseTable(rows);
    }
  catch (const std::invalid_argument &e)
    {
      throw std::runtime_error(filename + ": " + e.what());
    }
}

void ResponseTable::interpolate(
    const double p, const double q_over_p, Values &values, Values &d_dp, Values &d_dq_over_p) const
{
  std::size_t i, j;
  double      wp, dwp, wr, dwr;
  locate(p_, p, i, wp, dwp);
  locate(r_, q_over_p, j, wr, dwr);
  const std::size_t nr  = r_.size();
  const std::size_t i1  = std::min(i + 1, p_.size() - 1);
  const std::size_t j1  = std::min(j + 1, nr - 1);
  const Values     &v00 = values_[i * nr + j], &v01 = values_[i * nr + j1];
  const Values     &v10 = values_[i1 * nr + j], &v11 = values_[i1 * nr + j1];
  for (unsigned int k = 0; k < n_values; ++k)
    {
      const double a = v00[k] + wr * (v01[k] - v00[k]);
      const double b = v10[k] + wr * (v11[k] - v10[k]);
      values[k]      = a + wp * (b - a);
      d_dp[k]        = dwp * (b - a);
      d_dq_over_p[k] = dwr * ((1. - wp) * (v01[k] - v00[k]) + wp * (v11[k] - v10[k]));
    }
}
} // namespace fem
