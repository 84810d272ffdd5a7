#pragma once
/// Resource use of the running process, for run summaries.

namespace util
{
/// Peak resident set size of this process so far [MiB] (getrusage, ru_maxrss).
double peak_rss_mib();
} // namespace util
