#include "parallel_for.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace util
{
void parallel_for(const unsigned int                                             n_threads,
                  const std::size_t                                              n,
                  const std::function<void(std::size_t i, unsigned int worker)> &f)
{
  const unsigned int workers =
      static_cast<unsigned int>(std::min<std::size_t>(std::max(1u, n_threads), n));
  if (workers == 0)
    return;
  struct Failure
  {
    std::size_t        index = 0;
    std::exception_ptr error;
  };
  std::atomic<std::size_t> next{0};
  std::vector<Failure>     failures(workers);
  auto                     work = [&](const unsigned int worker) {
    for (std::size_t i; (i = next++) < n;)
      try
        {
          f(i, worker);
        }
      catch (...)
        {
          failures[worker] = {i, std::current_exception()};
          next             = n;
          return;
        }
  };
  {
    std::vector<std::thread> pool;
    pool.reserve(workers - 1);
    for (unsigned int w = 1; w < workers; ++w)
      pool.emplace_back(work, w);
    work(0);
    for (auto &t : pool)
      t.join();
  }
  const Failure *first = nullptr;
  for (const Failure &x : failures)
    if (x.error && (first == nullptr || x.index < first->index))
      first = &x;
  if (first != nullptr)
    std::rethrow_exception(first->error);
}
} // namespace util
