#pragma once
/// FEDEM_ASSERT(cond, msg): a Debug-only check of an internal invariant (STYLE.md: debug
/// asserts for invariants, always-on checks for user input). When `cond` is false it prints
/// the condition, `msg`, file and line to stderr and aborts. Release builds (NDEBUG) evaluate
/// neither `cond` nor `msg`.

#ifdef NDEBUG
#define FEDEM_ASSERT(cond, msg) static_cast<void>(false && (cond)) // never evaluated
#else
#define FEDEM_ASSERT(cond, msg)                                                                    \
  ((cond) ? static_cast<void>(0) : ::util::assertion_failed(#cond, (msg), __FILE__, __LINE__))
#endif

namespace util
{
/// Reports a failed FEDEM_ASSERT and aborts.
[[noreturn]] void
assertion_failed(const char *condition, const char *message, const char *file, int line);
} // namespace util
