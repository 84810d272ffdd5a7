#include "atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace util
{
namespace
{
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
