#include <engine/core/fs.hpp>
#include <engine/core/process.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

using namespace engine::core;

TEST(Process, FindsProgramsOnPathAndNotOthers) {
  auto t = find_program("true");
  ASSERT_FALSE(t.empty());
  EXPECT_EQ(t.filename(), "true");
  EXPECT_TRUE(find_program("no-such-program-engine-test").empty());
  EXPECT_TRUE(find_program("").empty());
}

TEST(Process, ExitCodesAndAMissingProgram) {
  EXPECT_EQ(*run_program(find_program("true"), {"true"}), 0);
  EXPECT_EQ(*run_program(find_program("false"), {"false"}), 1);
  auto r = run_program("/no/such/ffmpeg", {"ffmpeg"});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("/no/such/ffmpeg"), std::string::npos);
}

TEST(Process, ArgumentsAreNeverParsedByAShell) {
  auto dir = engine::test::temp_dir();
  auto marker = dir / "pwned";
  // text a user might give as an output folder: a shell would run the touch
  const std::string hostile = "x'; touch '" + marker.string() + "'; echo '$(touch " + marker.string() + ")";
  auto out = dir / "out.txt";
  auto child = ChildProcess::spawn(find_program("dd"), {"dd", "of=" + out.string(), "status=none"}, true);
  ASSERT_TRUE(child) << child.error().message;
  ASSERT_TRUE(child->write(hostile.data(), hostile.size()));
  EXPECT_EQ(*child->finish(), 0);
  EXPECT_EQ(*read_file(out), hostile);  // the bytes went through untouched
  EXPECT_EQ(*run_program(find_program("test"), {"test", "-n", hostile}), 0);
  EXPECT_FALSE(std::filesystem::exists(marker));
}

TEST(Process, WritingToAChildThatHasGoneIsAnErrorNotASignal) {
  auto child = ChildProcess::spawn(find_program("true"), {"true"}, true);
  ASSERT_TRUE(child);
  std::string frame(1 << 20, 'x');  // more than a pipe holds: the write must meet the closed end
  Status st;
  for (int k = 0; k < 8 && st; ++k) st = child->write(frame.data(), frame.size());
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("true: writing to it failed"), std::string::npos) << st.error().message;
  EXPECT_EQ(*child->finish(), 0);
}

TEST(Process, OneFileForOutputAndErrorsKeepsBoth) {
  auto dir = engine::test::temp_dir();
  auto log = dir / "both.log";
  // ls lists the folder on stdout and complains about the missing one on stderr
  auto rc = run_program(find_program("ls"), {"ls", "-d", dir.string(), (dir / "no-such-entry").string()}, log, log);
  ASSERT_TRUE(rc) << rc.error().message;
  EXPECT_NE(*rc, 0);
  const auto text = read_file(log).value_or("");
  EXPECT_NE(text.find(dir.string() + "\n"), std::string::npos) << text;
  EXPECT_NE(text.find("no-such-entry"), std::string::npos) << text;
}
