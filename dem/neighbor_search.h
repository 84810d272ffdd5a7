#pragma once
/// Broad phase: candidate pairs whose bounding circles (centroid, circumradius) come
/// closer than a skin, found with a cell list in O(N), kept in canonical order
/// (i < j, then the periodic image) so that results do not depend on hashing or threads.

#include "types.h"

#include <cstdint>
#include <vector>

namespace dem
{
/// Candidate pair: grain j seen through the periodic image shift H·(kx, ky).
struct CandidatePair
{
  int         i = 0, j = 0;
  std::int8_t kx = 0, ky = 0;

  bool operator<(const CandidatePair &o) const
  {
    if (i != o.i)
      return i < o.i;
    if (j != o.j)
      return j < o.j;
    if (kx != o.kx)
      return kx < o.kx;
    return ky < o.ky;
  }
  bool operator==(const CandidatePair &o) const
  {
    return i == o.i && j == o.j && kx == o.kx && ky == o.ky;
  }
};

/// Reusable storage of find_candidate_pairs (bins of the cell list), so that repeated
/// searches do not allocate once it has grown.
struct NeighborSearchWorkspace
{
  std::vector<int> bin_of, start, members, fill;
};

/// Builds the sorted list of pairs with |x_i − x_j − H k| < r_i + r_j + skin.
/// Without a periodic cell (periodic = false) k = 0 and H is ignored. With a periodic cell
/// the positions must lie inside it (scaled coordinates in [0, 1)) and each cell height
/// must exceed the largest cut-off, so that only the nearest images can touch; otherwise
/// std::runtime_error is thrown.
void find_candidate_pairs(const std::vector<Vec2>    &position,
                          const std::vector<double>  &radius,
                          double                      skin,
                          bool                        periodic,
                          const Mat2                 &cell,
                          std::vector<CandidatePair> &out);
/// The same search with caller-owned storage of the bins.
void find_candidate_pairs(const std::vector<Vec2>    &position,
                          const std::vector<double>  &radius,
                          double                      skin,
                          bool                        periodic,
                          const Mat2                 &cell,
                          std::vector<CandidatePair> &out,
                          NeighborSearchWorkspace    &work);

/// Reference O(N²) version of find_candidate_pairs, for tests.
void find_candidate_pairs_brute_force(const std::vector<Vec2>    &position,
                                      const std::vector<double>  &radius,
                                      double                      skin,
                                      bool                        periodic,
                                      const Mat2                 &cell,
                                      std::vector<CandidatePair> &out);
} // namespace dem
