#pragma once
/// The plain-text header in the 512-byte HDF5 user block of the state files of dem/ and the
/// checkpoints of fem/: a magic line, the format version, the file's size and the FNV-1a hash
/// of the bytes after the block. It is checked before HDF5 parses anything, because HDF5 1.10
/// reads damaged files out of bounds (the fuzzers found it), so a damaged file never reaches
/// HDF5.

#include <cstddef>
#include <cstdint>
#include <string>

namespace util::user_block
{
/// Bytes reserved before the HDF5 superblock (H5Pset_userblock).
constexpr std::size_t size = 512;

/// One kind of file.
struct Format
{
  const char *magic;   ///< the first line, without its newline
  int         version; ///< the only version this build writes and reads
  /// The refusal of an HDF5 file without this header (an older version, another kind).
  const char *hdf5_without_header;
  /// The refusal of bytes that are neither this kind nor HDF5.
  const char *foreign;
};

/// The header of a file of `file_size` bytes whose bytes after the block hash to `hash`,
/// padded with zeros to `size` bytes.
std::string header(const Format &format, std::uint64_t file_size, std::uint64_t hash);

/// Writes the header into the first `size` bytes of the complete file image `bytes`. Throws
/// std::runtime_error when the image is shorter than the block.
void stamp(const Format &format, std::string &bytes);

/// Checks the header, the size and the hash of the complete file image `bytes`. Throws
/// std::runtime_error saying what is wrong: `foreign` or `hdf5_without_header` without the
/// magic line; "truncated", "damaged header", "format version V, this build reads version
/// W", "truncated or damaged: N bytes where the header says M" or "damaged: the content does
/// not match its hash".
void check(const Format &format, const std::string &bytes);
} // namespace util::user_block
