// The MPI tests' main: MPI for the whole process, then GoogleTest on every rank. Every rank prints its own
// results, and a failure on any rank makes that rank's exit code, and mpirun's with it, non-zero.
#include <gtest/gtest.h>

#include "core/communicator.hpp"

int main(int argc, char** argv) {
  pdamp::MpiSession mpi(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
