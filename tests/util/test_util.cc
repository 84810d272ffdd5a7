#include "util/assert.h"
#include "util/atomic_file.h"
#include "util/hash.h"
#include "util/hdf5.h"
#include "util/parallel_for.h"
#include "util/user_block.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace
{
/// A fresh directory under the temporary directory, removed at the end of the test.
class TempDir
{
public:
  TempDir() : path_(fs::temp_directory_path() / ("fedem-util-test-" + std::to_string(::getpid())))
  {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string &name) const { return (path_ / name).string(); }

private:
  fs::path path_;
};
} // namespace

TEST(Hash, Fnv1aReferenceValues)
{
  // Reference values of the FNV-1a 64-bit hash (Fowler, Noll, Vo).
  EXPECT_EQ(util::fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(util::fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(util::fnv1a64("foobar"), 0x85944171f73967e8ull);
}

TEST(Hash, ContinuesOverPieces)
{
  const std::uint64_t h = util::fnv1a64(util::fnv1a64("foo"), "bar", 3);
  EXPECT_EQ(h, util::fnv1a64("foobar")) << "hashing in two pieces equals hashing the whole";
  static_assert(util::fnv1a64("") == util::fnv1a64_basis, "usable at compile time");
}

TEST(AtomicFile, WritesAndReplaces)
{
  TempDir           dir;
  const std::string path = dir.file("a.txt");
  util::write_file_atomically(path, "first");
  EXPECT_EQ(util::read_file(path), "first");
  const std::string binary("x\0y\n", 4);
  util::write_file_atomically(path, binary);
  EXPECT_EQ(util::read_file(path), binary) << "contents replaced byte for byte";
  EXPECT_FALSE(fs::exists(path + ".tmp")) << "no temporary file is left";
}

TEST(AtomicFile, FailedWriteKeepsTheOldFileAndNamesIt)
{
  TempDir           dir;
  const std::string path = dir.file("b.txt");
  util::write_file_atomically(path, "old");
  try
    {
      util::replace_file_atomically(path, [](const std::string &tmp) {
        std::ofstream(tmp) << "partial";
        throw std::runtime_error("disk full");
      });
      ADD_FAILURE() << "a failing writer did not throw";
    }
  catch (const std::runtime_error &e)
    {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find("disk full"), std::string::npos) << msg;
    }
  EXPECT_EQ(util::read_file(path), "old") << "the old contents survive a failed write";
  EXPECT_FALSE(fs::exists(path + ".tmp")) << "the temporary file is removed";

  const std::string missing = dir.file("no_such_dir/c.txt");
  try
    {
      util::write_file_atomically(missing, "x");
      ADD_FAILURE() << "writing into a missing directory succeeded";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
    }
  EXPECT_THROW(util::read_file(missing), std::runtime_error);
}

TEST(AtomicFile, ReadingADirectoryNamesIt)
{
  TempDir           dir;
  const std::string sub = dir.file("sub");
  fs::create_directories(sub);
  try
    {
      util::read_file(sub);
      ADD_FAILURE() << "reading a directory as a file succeeded";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_NE(std::string(e.what()).find("'" + sub + "'"), std::string::npos) << e.what();
    }
}

TEST(ParallelFor, EveryIndexOnceAndResultsIndependentOfThreads)
{
  const std::size_t   n = 1000;
  std::vector<double> reference;
  for (const unsigned int threads : {0u, 1u, 2u, 3u, 8u})
    {
      std::vector<int>    calls(n, 0);
      std::vector<double> result(n, 0.);
      util::parallel_for(threads, n, [&](const std::size_t i, const unsigned int worker) {
        ++calls[i];
        EXPECT_LT(worker, std::max(1u, threads));
        double x = 1. + i;
        for (int k = 0; k < static_cast<int>(i % 17); ++k)
          x = x * 1.0000001 + 1e-3; // uneven costs
        result[i] = x;
      });
      for (std::size_t i = 0; i < n; ++i)
        ASSERT_EQ(calls[i], 1) << "index " << i << " with " << threads << " threads";
      if (reference.empty())
        reference = result;
      EXPECT_EQ(result, reference) << threads << " threads";
    }
  int called = 0;
  util::parallel_for(4, 0, [&](std::size_t, unsigned int) { ++called; });
  EXPECT_EQ(called, 0) << "no call for an empty range";
}

TEST(ParallelFor, RethrowsTheLowestFailedIndex)
{
  for (const unsigned int threads : {1u, 2u, 4u})
    {
      std::atomic<int> after{0};
      try
        {
          util::parallel_for(threads, 100, [&](const std::size_t i, unsigned int) {
            if (i == 17 || i == 5)
              throw std::runtime_error("index " + std::to_string(i));
            if (i > 60)
              ++after;
          });
          ADD_FAILURE() << "no exception with " << threads << " threads";
        }
      catch (const std::runtime_error &e)
        {
          EXPECT_EQ(std::string(e.what()), "index 5") << threads << " threads";
        }
      EXPECT_LT(after.load(), 39) << "work stops after a failure (" << threads << " threads)";
    }
}

TEST(Hdf5, HandleAndCheckCarryHdf5sReason)
{
  util::hdf5::QuietErrors quiet;
  try
    {
      util::hdf5::Handle fapl = util::hdf5::file_access();
      util::hdf5::Handle f(H5Fopen("/nonexistent_dir_fedem/x.h5", H5F_ACC_RDONLY, fapl.get()),
                           H5Fclose,
                           "cannot open x.h5");
      ADD_FAILURE() << "opening a missing file gave a handle";
    }
  catch (const std::runtime_error &e)
    {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind("cannot open x.h5 (HDF5: ", 0), 0u) << msg;
    }
  EXPECT_THROW(util::hdf5::check(-1, "failing call"), std::runtime_error);
  EXPECT_NO_THROW(util::hdf5::check(0, "succeeding call"));
}

TEST(Hdf5, FileAccessWithoutLocking)
{
  util::hdf5::Handle fapl = util::hdf5::file_access();
#if H5_VERSION_GE(1, 10, 7)
  hbool_t use = 1, ignore = 0;
  ASSERT_GE(H5Pget_file_locking(fapl.get(), &use, &ignore), 0);
  EXPECT_FALSE(use) << "file locking is off (STACK.md)";
#endif
  TempDir           dir;
  const std::string path = dir.file("h.h5");
  {
    util::hdf5::Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()),
                         H5Fclose,
                         "cannot create h.h5");
    f.close("cannot close h.h5");
    EXPECT_EQ(f.get(), -1) << "a closed handle owns nothing";
  }
  EXPECT_GT(H5Fis_hdf5(path.c_str()), 0);
}

TEST(Assert, DebugOnly)
{
  int  evaluated = 0;
  auto cond      = [&evaluated] {
    ++evaluated;
    return true;
  };
  FEDEM_ASSERT(cond(), "never fails");
#ifdef NDEBUG
  EXPECT_EQ(evaluated, 0) << "Release builds do not evaluate the condition";
#else
  EXPECT_EQ(evaluated, 1) << "Debug builds evaluate the condition";
  EXPECT_DEATH(FEDEM_ASSERT(1 + 1 == 3, "arithmetic"), "1 \\+ 1 == 3.*arithmetic");
#endif
}

TEST(AtomicFile, CheckWrittenNamesTheFileOfAFailedStream)
{
  TempDir           dir;
  const std::string good = dir.file("good.csv");
  std::ofstream     out(good);
  out << "a,b\n";
  EXPECT_NO_THROW(util::check_written(out, good)) << "a good stream passes";
  if (!fs::exists("/dev/full"))
    GTEST_SKIP() << "no /dev/full";
  std::ofstream full("/dev/full");
  full << "x\n"; // buffered: the write fails at the flush of the check
  try
    {
      util::check_written(full, "/dev/full");
      ADD_FAILURE() << "a write to a full device passed the check";
    }
  catch (const std::runtime_error &e)
    {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("cannot write '/dev/full'"), std::string::npos) << msg;
      EXPECT_NE(msg.find("No space left"), std::string::npos) << msg;
    }
}

namespace
{
const util::user_block::Format test_format{"test-kind", 3, "hdf5 but not test-kind", "foreign"};

/// The refusal of check(), or "" when it accepts.
std::string refusal(const std::string &bytes)
{
  try
    {
      util::user_block::check(test_format, bytes);
      return "";
    }
  catch (const std::runtime_error &e)
    {
      return e.what();
    }
}

/// A stamped image: the block, then an HDF5 signature and some content.
std::string stamped_image()
{
  std::string bytes(util::user_block::size, '\0');
  bytes += std::string("\x89HDF\r\n\x1a\n", 8) + "content of the file";
  util::user_block::stamp(test_format, bytes);
  return bytes;
}
} // namespace

TEST(UserBlock, HeaderIsTheDocumentedText)
{
  // the layout the state files and checkpoints on disk carry: changing it breaks every file
  const std::string h = util::user_block::header(test_format, 1000, 0xabcdefull);
  ASSERT_EQ(h.size(), util::user_block::size);
  EXPECT_EQ(h.substr(0, h.find('\0')),
            "test-kind\nformat_version 3\nsize 1000\nfnv1a64 0000000000abcdef\n");
  EXPECT_EQ(h.find_first_not_of('\0', h.find('\0')), std::string::npos);
}

TEST(UserBlock, StampedImageIsAcceptedAndEveryDamageRefusedWithItsReason)
{
  const std::string good = stamped_image();
  EXPECT_EQ(refusal(good), "");
  const std::uint64_t hash = util::fnv1a64(util::fnv1a64_basis,
                                           good.data() + util::user_block::size,
                                           good.size() - util::user_block::size);
  EXPECT_EQ(good.substr(0, util::user_block::size),
            util::user_block::header(test_format, good.size(), hash));

  EXPECT_EQ(refusal(""), "foreign");
  EXPECT_EQ(refusal("random bytes"), "foreign");
  EXPECT_EQ(refusal(good.substr(util::user_block::size)), "hdf5 but not test-kind");
  std::string other_kind = good;
  other_kind[0]          = 'T'; // the HDF5 signature at 512 stays
  EXPECT_EQ(refusal(other_kind), "hdf5 but not test-kind");
  EXPECT_NE(refusal(good.substr(0, 100)).find("truncated: 100 bytes"), std::string::npos);
  EXPECT_NE(refusal(good.substr(0, good.size() - 1)).find("truncated or damaged"),
            std::string::npos);

  std::string version = good;
  version.replace(version.find("format_version 3"), 16, "format_version 4");
  EXPECT_EQ(refusal(version), "format version 4, this build reads version 3");
  std::string header                 = good;
  header[util::user_block::size - 1] = 'x'; // in the zero padding
  EXPECT_EQ(refusal(header), "damaged header");
  std::string unparsable = good;
  unparsable.replace(unparsable.find("size"), 4, "SIZE");
  EXPECT_EQ(refusal(unparsable), "damaged header");
  std::string content = good;
  content[good.size() - 3] ^= 1;
  EXPECT_EQ(refusal(content), "damaged: the content does not match its hash");

  std::string tiny(10, 'a');
  EXPECT_THROW(util::user_block::stamp(test_format, tiny), std::runtime_error);
}
