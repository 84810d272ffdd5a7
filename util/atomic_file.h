#pragma once
/// Files replaced atomically: written under a temporary name, flushed to disk, renamed.

#include <functional>
#include <ostream>
#include <string>

namespace util
{
/// Calls `write(tmp)` to create the file `tmp` = `path + ".tmp"`, flushes it to disk (fsync)
/// and renames it to `path`, so that `path` holds either its old or its complete new
/// contents. On any failure the temporary file is removed and std::runtime_error names
/// `path` and the reason (the message of an exception thrown by `write` included).
void replace_file_atomically(const std::string                                 &path,
                             const std::function<void(const std::string &tmp)> &write);

/// replace_file_atomically() with `bytes` as the new contents.
void write_file_atomically(const std::string &path, const std::string &bytes);

/// Throws std::runtime_error "cannot write '`path`': …" when the stream `out` writing
/// `path` has failed (a full disk, an unwritable file); call it after writing and flushing.
/// The test hook FEDEM_FAULT_WRITE (tests/faults/) counts these checks with the atomic
/// replacements and can make one of them fail.
void check_written(std::ostream &out, const std::string &path);

/// The contents of the file `path`; throws std::runtime_error naming it when unreadable.
std::string read_file(const std::string &path);
} // namespace util
