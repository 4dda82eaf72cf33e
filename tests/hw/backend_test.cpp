// The factory the CLI calls for --backend franka.
#include <gtest/gtest.h>

#include "brickkit/errors.hpp"
#include "brickkit/franka_backend.hpp"
#include "test_util.hpp"

namespace brickkit {
namespace {

TEST(FrankaBackend, WithoutLibfrankaTheFactorySaysHowToBuildIt) {
  if (BuiltWithFranka()) GTEST_SKIP() << "this build has libfranka";
  try {
    MakeFrankaBackend(testing::SourcePath("config/franka.yaml"));
    FAIL() << "expected a BackendError";
  } catch (const BackendError& e) {
    EXPECT_STREQ(e.what(),
                 "brickkit was built without libfranka: --backend franka needs it; install "
                 "libfranka (https://github.com/frankaemika/libfranka) and rebuild with "
                 "-DBRICKKIT_WITH_FRANKA=ON");
  }
}

}  // namespace
}  // namespace brickkit
