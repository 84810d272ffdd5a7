#include "user_block.h"

#include "hash.h"

#include <cstdio>
#include <stdexcept>

namespace util::user_block
{
namespace
{
std::uint64_t hash_after_block(const std::string &bytes)
{
  return fnv1a64(fnv1a64_basis, bytes.data() + size, bytes.size() - size);
}

/// Whether `bytes` hold the HDF5 signature at one of its allowed offsets (0, 512, 1024, ...).
bool has_hdf5_signature(const std::string &bytes)
{
  static const std::string signature("\x89HDF\r\n\x1a\n", 8);
  for (std::size_t at = 0; at + signature.size() <= bytes.size(); at = at == 0 ? 512 : 2 * at)
    if (bytes.compare(at, signature.size(), signature) == 0)
      return true;
  return false;
}
} // namespace

std::string header(const Format &format, std::uint64_t file_size, std::uint64_t hash)
{
  char text[size];
  std::snprintf(text,
                sizeof text,
                "%s\nformat_version %d\nsize %llu\nfnv1a64 %016llx\n",
                format.magic,
                format.version,
                static_cast<unsigned long long>(file_size),
                static_cast<unsigned long long>(hash));
  std::string block(text);
  block.resize(size, '\0');
  return block;
}

void stamp(const Format &format, std::string &bytes)
{
  if (bytes.size() < size)
    throw std::runtime_error("the file image (" + std::to_string(bytes.size()) +
                             " bytes) is shorter than its user block");
  bytes.replace(0, size, header(format, bytes.size(), hash_after_block(bytes)));
}

void check(const Format &format, const std::string &bytes)
{
  const std::string magic_line = std::string(format.magic) + "\n";
  if (bytes.compare(0, magic_line.size(), magic_line) != 0)
    throw std::runtime_error(has_hdf5_signature(bytes) ? format.hdf5_without_header
                                                       : format.foreign);
  if (bytes.size() < size)
    throw std::runtime_error("truncated: " + std::to_string(bytes.size()) + " bytes");
  const std::string  block(bytes.data(), size);
  int                version   = -1;
  unsigned long long file_size = 0, hash = 0;
  if (std::sscanf(block.c_str() + magic_line.size(),
                  "format_version %d\nsize %llu\nfnv1a64 %llx",
                  &version,
                  &file_size,
                  &hash) != 3)
    throw std::runtime_error("damaged header");
  if (version != format.version)
    throw std::runtime_error("format version " + std::to_string(version) +
                             ", this build reads version " + std::to_string(format.version));
  if (block != header(format, file_size, hash))
    throw std::runtime_error("damaged header");
  if (file_size != bytes.size())
    throw std::runtime_error("truncated or damaged: " + std::to_string(bytes.size()) +
                             " bytes where the header says " + std::to_string(file_size));
  if (hash_after_block(bytes) != hash)
    throw std::runtime_error("damaged: the content does not match its hash");
}
} // namespace util::user_block
