#include "atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace util
{
namespace
{
/// Test hook of the fault tests (tests/faults/write_failure.sh): with FEDEM_FAULT_WRITE =
/// "<text>:<n>" the n-th write (counted from 1 in this process: atomic replacements and
/// check_written calls) of a file whose path contains <text> fails as a full disk would: a
/// temporary file is cut to half its size and the write reports an error.
bool injected_write_failure(const std::string &path)
{
  static const std::pair<std::string, long> rule = []() -> std::pair<std::string, long> {
    const char *spec = std::getenv("FEDEM_FAULT_WRITE");
    if (!spec)
      return {"", 0};
    const std::string text(spec);
    const auto        colon = text.rfind(':');
    if (colon == std::string::npos)
      return {"", 0};
    return {text.substr(0, colon), std::atol(text.c_str() + colon + 1)};
  }();
  static std::atomic<long> count{0};
  return rule.second > 0 && path.find(rule.first) != std::string::npos && ++count == rule.second;
}

void sync_to_disk(const std::string &path)
{
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0)
    throw std::runtime_error("cannot reopen '" + path + "' to flush it");
  const int status = ::fsync(fd);
  ::close(fd);
  if (status != 0)
    throw std::runtime_error("cannot flush '" + path + "' to disk");
}
} // namespace

void replace_file_atomically(const std::string                                 &path,
                             const std::function<void(const std::string &tmp)> &write)
{
  const std::string tmp = path + ".tmp";
  try
    {
      write(tmp);
      if (injected_write_failure(path))
        {
          std::filesystem::resize_file(tmp, std::filesystem::file_size(tmp) / 2);
          throw std::runtime_error("no space left on device (injected by FEDEM_FAULT_WRITE)");
        }
      sync_to_disk(tmp);
      if (std::rename(tmp.c_str(), path.c_str()) != 0)
        throw std::runtime_error("cannot rename '" + tmp + "' to it");
    }
  catch (const std::exception &e)
    {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write '" + path + "': " + e.what());
    }
}

void write_file_atomically(const std::string &path, const std::string &bytes)
{
  replace_file_atomically(path, [&bytes](const std::string &tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw std::runtime_error("cannot create '" + tmp + "'");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out)
      throw std::runtime_error("cannot write " + std::to_string(bytes.size()) + " bytes to '" +
                               tmp + "'");
  });
}

void check_written(std::ostream &out, const std::string &path)
{
  errno = 0;
  out.flush();
  const int error = errno;
  if (injected_write_failure(path))
    {
      out.setstate(std::ios::badbit);
      throw std::runtime_error("cannot write '" + path +
                               "': no space left on device (injected by FEDEM_FAULT_WRITE)");
    }
  if (!out)
    throw std::runtime_error("cannot write '" + path +
                             "': " + (error ? std::strerror(error) : "the write failed"));
}

std::string read_file(const std::string &path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error("cannot open '" + path + "' for reading");
  try
    {
      std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (in.bad())
        throw std::runtime_error("read error");
      return bytes;
    }
  catch (const std::exception &e) // libstdc++ throws from underflow, e.g. for a directory
    {
      throw std::runtime_error("cannot read '" + path + "': " + e.what());
    }
}
} // namespace util
