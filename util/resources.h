#pragma once
/// Resource use of the running process, for run summaries.

namespace util
{
/// Peak resident set size of this process so far [MiB] (getrusage, ru_maxrss).
double peak_rss_mib();

/// CPU time of the calling thread [s] (CLOCK_THREAD_CPUTIME_ID): on a shared machine far
/// less inflated by the load than the wall clock, and per task of a parallel map.
double thread_cpu_seconds();

/// CPU time of this process so far, user and system, all threads [s] (getrusage).
double process_cpu_seconds();
} // namespace util
