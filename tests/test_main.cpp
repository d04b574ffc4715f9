// The tests' main: as pacstudio's own (app/main.cpp), the process keeps
// large blocks for reuse before anything allocates them, so the tests that
// train priors and roll them out run as the product does.
#include <gtest/gtest.h>

#include "core/util/allocator.h"

int main(int argc, char** argv) {
  pac::KeepLargeBlocksForReuse();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
