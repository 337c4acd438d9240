#include "temp_dir_test.h"

#include <unistd.h>

#include <string>

namespace lightshafts::testing {

void TempDirTest::SetUp() {
  const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
  dir_ = std::filesystem::temp_directory_path() /
         ("lightshafts_" + std::string(t->test_suite_name()) + "_" + std::to_string(::getpid()) + "_" + t->name());
  std::filesystem::remove_all(dir_);
  std::filesystem::create_directories(dir_);
}

void TempDirTest::TearDown() {
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

}  // namespace lightshafts::testing
