// A test that works in an empty temporary folder of its own (named after the suite, the process
// and the test, so parallel ctest runs never share one), removed when the test ends.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>

namespace lightshafts::testing {

class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  std::filesystem::path dir_;
};

}  // namespace lightshafts::testing
