// The checkpoint file (fem/hdf5_io.h, format version 2): read back as written, and a
// damaged file refused with the reason before HDF5 parses it (the fuzzer found HDF5 1.10
// reading damaged files out of bounds), or, past the header, before a declared size is
// allocated.
#include "fem/hdf5_io.h"
#include "util/atomic_file.h"
#include "util/hash.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;

namespace
{
fs::path scratch(const std::string &name)
{
  const fs::path dir =
      fs::temp_directory_path() / ("fedem-checkpoint-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string refusal(const std::string &path)
{
  try
    {
      fem::read_blob_file(path);
    }
  catch (const std::runtime_error &e)
    {
      return e.what();
    }
  return "";
}

fem::BlobFile example()
{
  fem::BlobFile f;
  f.header = "problem biaxial\nstep 1\n";
  f.blobs  = {{"position", std::string("\0\1\2", 3)}, {"rank_0", std::string(1000, 'x')}};
  return f;
}
} // namespace

TEST(CheckpointFile, ReadBackAsWrittenBehindItsHeader)
{
  const std::string path = scratch("a.h5").string();
  fem::write_blob_file(path, example());
  const fem::BlobFile g = fem::read_blob_file(path);
  EXPECT_EQ(g.header, example().header);
  EXPECT_EQ(g.blobs, example().blobs);
  const std::string bytes = util::read_file(path);
  EXPECT_EQ(
      bytes.rfind("fedem-checkpoint\nformat_version 2\nsize " + std::to_string(bytes.size()) + "\n",
                  0),
      0u)
      << "the user block starts with the header";
  fs::remove_all(fs::path(path).parent_path());
}

TEST(CheckpointFile, ADamagedFileIsRefusedBeforeHdf5)
{
  const std::string path = scratch("b.h5").string();
  fem::write_blob_file(path, example());
  const std::string good = util::read_file(path);
  for (const double at : {0.0, 0.05, 0.2, 0.5, 0.9, 0.999})
    {
      std::string bad = good;
      bad[static_cast<std::size_t>(at * bad.size())] ^= 0x10;
      util::write_file_atomically(path, bad);
      const std::string why = refusal(path);
      EXPECT_NE(why.find(path), std::string::npos) << "flip at " << at << ": " << why;
      const std::size_t k = static_cast<std::size_t>(at * bad.size());
      // a damaged first byte leaves an HDF5 file (its signature at 512) without our header
      EXPECT_NE(why.find(k == 0    ? "without the header of a checkpoint"
                         : k < 512 ? "damaged header"
                                   : "does not match its hash"),
                std::string::npos)
          << "flip at byte " << k << ": " << why;
    }
  util::write_file_atomically(path, good.substr(0, good.size() - 1));
  EXPECT_NE(refusal(path).find("truncated"), std::string::npos) << refusal(path);
  util::write_file_atomically(path, good.substr(512));
  EXPECT_NE(refusal(path).find("without the header"), std::string::npos) << refusal(path);
  fs::remove_all(fs::path(path).parent_path());
}

TEST(CheckpointFile, ADeclaredSizeBeyondTheFileIsNotAllocated)
{
  // A well-formed file (correct header and hash) whose /header dataset declares 2 GiB that
  // the file does not store (chunked, never written): refused, nothing allocated.
  const std::string path = scratch("c.h5").string();
  {
    const hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5Pset_userblock(fcpl, 512);
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
    const hid_t str  = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, 17);
    const hid_t scalar = H5Screate(H5S_SCALAR);
    const hid_t magic  = H5Acreate2(file, "magic", str, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(magic, str, "fedem-checkpoint");
    const int   version = 2;
    const hid_t v =
        H5Acreate2(file, "format_version", H5T_NATIVE_INT, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(v, H5T_NATIVE_INT, &version);
    const unsigned long long hash = 0;
    const hid_t              h =
        H5Acreate2(file, "fnv1a64", H5T_NATIVE_ULLONG, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(h, H5T_NATIVE_ULLONG, &hash);
    const hsize_t n = hsize_t(1) << 31, chunk = 1024;
    const hid_t   space = H5Screate_simple(1, &n, nullptr);
    const hid_t   dcpl  = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 1, &chunk);
    const hid_t set =
        H5Dcreate2(file, "header", H5T_NATIVE_UINT8, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    for (const hid_t id : {set, dcpl, space, h, v, magic, scalar, str, fcpl})
      H5Idec_ref(id);
    H5Fclose(file);
  }
  const std::string bytes       = util::read_file(path);
  char              header[512] = {};
  std::snprintf(header,
                sizeof header,
                "fedem-checkpoint\nformat_version 2\nsize %zu\nfnv1a64 %016llx\n",
                bytes.size(),
                static_cast<unsigned long long>(
                    util::fnv1a64(util::fnv1a64_basis, bytes.data() + 512, bytes.size() - 512)));
  util::write_file_atomically(path, std::string(header, 512) + bytes.substr(512));
  const std::string why = refusal(path);
  EXPECT_NE(why.find("dataset header declares 2147483648 bytes, more than the file stores"),
            std::string::npos)
      << why;
  fs::remove_all(fs::path(path).parent_path());
}
