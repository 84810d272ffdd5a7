#include "condensed_tangent_record.h"

#include <algorithm>
#include <limits>

namespace coupling
{
const char *to_string(const FallbackReason reason)
{
  switch (reason)
    {
    case FallbackReason::no_network:
      return "no_network";
    case FallbackReason::singular:
      return "singular";
    case FallbackReason::not_finite:
      return "not_finite";
    case FallbackReason::other:
      break;
    }
  return "other";
}

FallbackReason fallback_reason(const dem::CondensedTangentResult &r)
{
  if (r.n_grains == 0)
    return r.n_rattlers > 0 ? FallbackReason::no_network : FallbackReason::other;
  // condense_contact_network() refuses below this estimate (and a failed factorisation
  // leaves it at 0); above it only a non-finite tangent remains
  return r.reciprocal_condition >= 1e-12 ? FallbackReason::not_finite : FallbackReason::singular;
}

unsigned long long CondensedTangentRecord::Counts::total_fallbacks() const
{
  unsigned long long n = 0;
  for (const unsigned long long f : fallbacks)
    n += f;
  return n;
}

double CondensedTangentRecord::Counts::sliding_fraction() const
{
  return contacts > 0 ? static_cast<double>(sliding) / static_cast<double>(contacts)
                      : std::numeric_limits<double>::quiet_NaN();
}

void CondensedTangentRecord::Counts::add(const Counts &o)
{
  condensations += o.condensations;
  for (unsigned int k = 0; k < n_fallback_reasons; ++k)
    fallbacks[k] += o.fallbacks[k];
  contacts += o.contacts;
  sliding += o.sliding;
}

void CondensedTangentRecord::set_log(std::ostream *log)
{
  const std::lock_guard<std::mutex> lock(mutex_);
  log_ = log;
}

void CondensedTangentRecord::record(const unsigned int step, const dem::CondensedTangentResult &r)
{
  const std::lock_guard<std::mutex> lock(mutex_);
  if (step > steps_.size())
    {
      steps_.resize(step);
      logged_.resize(step, {});
    }
  Counts &c = steps_[step - 1];
  ++c.condensations;
  c.contacts += static_cast<unsigned long long>(r.n_contacts);
  c.sliding += static_cast<unsigned long long>(r.n_sliding);
  if (r.ok)
    return;
  const auto k = static_cast<unsigned int>(fallback_reason(r));
  ++c.fallbacks[k];
  // the earliest step's, the least of its messages: the same for any evaluation order
  if (first_steps_[k] == 0 || step < first_steps_[k] ||
      (step == first_steps_[k] && r.message < first_messages_[k]))
    {
      first_steps_[k]    = step;
      first_messages_[k] = r.message;
    }
  if (log_ && !logged_[step - 1][k])
    {
      logged_[step - 1][k] = true;
      *log_ << "DEM RVE: step " << step << ": the condensed tangent fell back to the probe "
            << "tangent (" << to_string(static_cast<FallbackReason>(k)) << ": " << r.message
            << "); further '" << to_string(static_cast<FallbackReason>(k))
            << "' fallbacks of this step are counted in summary.json, not logged" << std::endl;
    }
}

void CondensedTangentRecord::note_commit(const unsigned int commits)
{
  const std::lock_guard<std::mutex> lock(mutex_);
  committed_steps_ = std::max(committed_steps_, commits);
}

unsigned int CondensedTangentRecord::committed_steps() const
{
  const std::lock_guard<std::mutex> lock(mutex_);
  return committed_steps_;
}

std::vector<CondensedTangentRecord::Counts> CondensedTangentRecord::steps() const
{
  const std::lock_guard<std::mutex> lock(mutex_);
  return steps_;
}

CondensedTangentRecord::Counts CondensedTangentRecord::total() const
{
  const std::lock_guard<std::mutex> lock(mutex_);
  Counts                            t;
  for (const Counts &c : steps_)
    t.add(c);
  return t;
}

std::array<std::string, n_fallback_reasons> CondensedTangentRecord::first_messages() const
{
  const std::lock_guard<std::mutex> lock(mutex_);
  return first_messages_;
}
} // namespace coupling
