#pragma once
/// One loop over indices on a few threads, with results that do not depend on the schedule.

#include <cstddef>
#include <functional>

namespace util
{
/// Calls `f(i, worker)` once for every i in [0, n) on min(n_threads, n) threads (worker 0 is
/// the calling thread; n_threads = 0 counts as 1). Indices are handed out dynamically, one at
/// a time, so uneven costs balance; `f` must store what it computes at index i (never
/// accumulate across indices), so that results are independent of the thread count and of
/// which thread ran which index. After an exception no new index is started; once all
/// threads have stopped, the exception of the lowest failed index is rethrown.
void parallel_for(unsigned int                                                   n_threads,
                  std::size_t                                                    n,
                  const std::function<void(std::size_t i, unsigned int worker)> &f);
} // namespace util
