#include "test_support.hpp"

#include <engine/core/process.hpp>

#include <sys/wait.h>

#include <cstdio>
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

void report_partial_skip(const std::string& what) {
  std::printf("[ PARTIAL  ] not checked: %s\n", what.c_str());
  ::testing::Test::RecordProperty("skipped", what);
}

ToolRun run_tool(const std::filesystem::path& program, const std::vector<std::string>& args) {
  static int serial = 0;
  const auto base = std::filesystem::temp_directory_path() / ("engine_" + std::to_string(::getpid()));
  std::filesystem::create_directories(base);
  const auto out = base / ("tool_" + std::to_string(serial) + ".out"), err = base / ("tool_" + std::to_string(serial) + ".err");
  ++serial;
  std::vector<std::string> argv{program.filename().string()};
  argv.insert(argv.end(), args.begin(), args.end());
  ToolRun r;
  auto child = core::ChildProcess::spawn(program, argv, false, out, err);
  if (!child) {
    r.err = child.error().message;
    return r;
  }
  auto code = child->finish();
  if (code) r.rc = *code;
  else r.signal = 1, r.err = code.error().message + "\n";
  r.out = core::read_file(out).value_or("");
  r.err += core::read_file(err).value_or("");
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace engine::test
