#include <engine/core/fs.hpp>
#include <engine/core/process.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <signal.h>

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

TEST(Process, AChildThatHangsIsStoppedAndOneKilledBySignalIsNamed) {
  // finish_within: a child that ends in time gives its code; one that does not is killed and
  // reaped (no zombie left); a signal is named
  auto quick = ChildProcess::spawn("/bin/sh", {"sh", "-c", "exit 4"}, false);
  ASSERT_TRUE(quick);
  auto q = quick->finish_within(60.0);
  ASSERT_TRUE(q) << q.error().message;
  EXPECT_EQ(*q, 4);
  auto hang = ChildProcess::spawn("/bin/sleep", {"sleep", "600"}, false);
  ASSERT_TRUE(hang);
  const pid_t pid = hang->pid();
  auto h = hang->finish_within(0.2);
  ASSERT_FALSE(h);
  EXPECT_NE(h.error().message.find("did not finish within"), std::string::npos) << h.error().message;
  EXPECT_NE(::kill(pid, 0), 0);  // reaped: the pid is gone
  auto segv = ChildProcess::spawn("/bin/sh", {"sh", "-c", "kill -SEGV $$"}, false);
  ASSERT_TRUE(segv);
  auto s = segv->finish_within(60.0);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("signal 11 (SIGSEGV)"), std::string::npos) << s.error().message;
}
