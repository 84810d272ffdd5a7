#pragma once
/// 64-bit FNV-1a hash (Fowler–Noll–Vo), used for checkpoint checksums and point keys.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace util
{
/// FNV-1a offset basis: the hash of no bytes.
constexpr std::uint64_t fnv1a64_basis = 14695981039346656037ull;

/// Continues the hash `h` over the `n` bytes at `data`.
constexpr std::uint64_t fnv1a64(std::uint64_t h, const char *data, std::size_t n)
{
  for (std::size_t i = 0; i < n; ++i)
    {
      h ^= static_cast<unsigned char>(data[i]);
      h *= 1099511628211ull;
    }
  return h;
}

/// Hash of the bytes of `bytes`, from the offset basis.
constexpr std::uint64_t fnv1a64(std::string_view bytes)
{
  return fnv1a64(fnv1a64_basis, bytes.data(), bytes.size());
}
} // namespace util
