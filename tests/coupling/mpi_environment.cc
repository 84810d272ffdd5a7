// Initialises MPI (and p4est through deal.II, limited to one deal.II thread) once for a
// coupling GoogleTest binary that gtest_main drives; finalises it after the last test.
#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <memory>

namespace
{
class MpiEnvironment : public ::testing::Environment
{
public:
  void SetUp() override
  {
    static int    argc   = 1;
    static char   name[] = "coupling_tests";
    static char  *args[] = {name, nullptr};
    static char **argv   = args;
    mpi_ = std::make_unique<dealii::Utilities::MPI::MPI_InitFinalize>(argc, argv, 1);
  }
  void TearDown() override { mpi_.reset(); }

private:
  std::unique_ptr<dealii::Utilities::MPI::MPI_InitFinalize> mpi_;
};

[[maybe_unused]] ::testing::Environment *const environment =
    ::testing::AddGlobalTestEnvironment(new MpiEnvironment);
} // namespace
