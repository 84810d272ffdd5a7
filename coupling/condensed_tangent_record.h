#pragma once
/// What the condensed tangent of the DEM RVE material did (MODEL.md §9, coupling/README.md,
/// "Tangents"): every condensation of a trial RVE's contact network, its sliding contacts,
/// and each fallback to the probe tangent where the network could not be condensed, by
/// reason and by load step, for all the points cloned from one prototype.

#include "dem/condensed_tangent.h"

#include <array>
#include <mutex>
#include <ostream>
#include <string>
#include <vector>

namespace coupling
{
/// Why dem::condense_contact_network() gave no tangent (the probe tangent is used instead).
enum class FallbackReason
{
  no_network, ///< every grain a rattler: no load-bearing contact network
  singular,   ///< K_gg singular: SparseLU failed or 1/cond < 1e-12 (a mechanism, e.g. grains
              ///< held only by sliding contacts)
  not_finite, ///< the condensed tangent is not finite
  other       ///< anything else (walls or force fields: not linearised)
};

constexpr unsigned int n_fallback_reasons = 4;

/// "no_network", "singular", "not_finite", "other" (the summary.json key suffixes).
const char *to_string(FallbackReason reason);

/// The reason of a failed condensation, from its counts (a network with no kept grain but
/// with rattlers: no_network; with kept grains: singular below 1/cond = 1e-12, else
/// not_finite; neither: other).
FallbackReason fallback_reason(const dem::CondensedTangentResult &result);

/**
 * Counts of the condensed tangents of all the points of one prototype (shared by its
 * clones; thread safe: the points record concurrently, under a mutex; the counts are
 * integers, so their sums do not depend on the order). A condensation is attributed to
 * load step k = the point's commits in this process + 1, its attempts and Newton iterations
 * included. With a log, the first fallback of each reason in each step is logged (the reason
 * and the network of that point), later ones are only counted. Counts are those of this
 * process's points (with MPI: of one rank) since the process started (after a restart: of
 * the steps since the restart, as fem::MaterialStatistics).
 */
class CondensedTangentRecord
{
public:
  /// The counts of one load step (or of the run).
  struct Counts
  {
    unsigned long long condensations = 0; ///< networks condensed (fallbacks included)
    std::array<unsigned long long, n_fallback_reasons> fallbacks{}; ///< by FallbackReason
    unsigned long long contacts = 0; ///< contacts between kept grains, summed over networks
    unsigned long long sliding  = 0; ///< of those, at the Coulomb limit (sliding)

    unsigned long long total_fallbacks() const;
    /// sliding / contacts [-], NaN without a contact.
    double sliding_fraction() const;
    void   add(const Counts &other);
  };

  /// The log of the fallbacks (nullptr: none; not owned, must outlive the record).
  void set_log(std::ostream *log);

  /// Records one condensation of load step `step` (1-based) and, when !result.ok, its
  /// fallback.
  void record(unsigned int step, const dem::CondensedTangentResult &result);

  /// A point has committed its `commits`-th step in this process.
  void note_commit(unsigned int commits);
  /// The most steps a point has committed in this process (the steps of this process).
  unsigned int committed_steps() const;

  /// Counts per load step, index step − 1 (steps without a condensation: zero counts).
  std::vector<Counts> steps() const;
  /// Counts of the whole run.
  Counts total() const;
  /// The message of a fallback of each reason in the earliest step it occurred ("" when
  /// none; of that step's, the least, so that it does not depend on the evaluation order).
  std::array<std::string, n_fallback_reasons> first_messages() const;

private:
  mutable std::mutex                                mutex_;
  std::ostream                                     *log_             = nullptr;
  unsigned int                                      committed_steps_ = 0;
  std::vector<Counts>                               steps_;
  std::vector<std::array<bool, n_fallback_reasons>> logged_; ///< per step and reason
  std::array<std::string, n_fallback_reasons>       first_messages_;
  std::array<unsigned int, n_fallback_reasons>      first_steps_{}; ///< 0: none yet
};
} // namespace coupling
