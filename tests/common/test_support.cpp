#include "test_support.hpp"

#include <cstdlib>
#include <unistd.h>

namespace engine::test {

std::filesystem::path source_dir() { return ENGINE_TEST_SOURCE_DIR; }

std::filesystem::path data_dir() { return core::shared_data_dir(ENGINE_TEST_DATA_DIR); }

std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "engine_test";
  for (char& c : name)
    if (c == '/') c = '_';
  auto dir = std::filesystem::temp_directory_path() / ("engine_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace engine::test
