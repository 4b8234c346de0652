#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <thread>

using namespace engine::core;

TEST(Fs, AtomicWriteThenRead) {
  auto dir = engine::test::temp_dir();
  auto path = dir / "a.txt";
  ASSERT_TRUE(write_file_atomic(path, "hello").has_value());
  ASSERT_TRUE(write_file_atomic(path, "world!").has_value());
  auto text = read_file(path);
  ASSERT_TRUE(text);
  EXPECT_EQ(*text, "world!");
  // no temp file left behind
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(Fs, MissingFileNamesPath) {
  auto r = read_file("/nonexistent/dir/file.bvh");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
  EXPECT_NE(r.error().message.find("/nonexistent/dir/file.bvh"), std::string::npos);
}

TEST(Fs, WriteIntoMissingFolderFails) {
  auto s = write_file_atomic("/nonexistent/dir/out.bin", "x");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::io_error);
}

namespace {
std::size_t entries(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}
}  // namespace

TEST(Fs, ReadRefusesWhatIsNotARegularFile) {
  auto dir = engine::test::temp_dir();
  std::filesystem::create_directory(dir / "model.glb");  // a folder with a model's extension
  auto r = read_file(dir / "model.glb");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("model.glb: is a directory"), std::string::npos) << r.error().message;
  ASSERT_EQ(::mkfifo((dir / "pipe.bvh").c_str(), 0600), 0);  // would block a plain open forever
  r = read_file(dir / "pipe.bvh");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("pipe.bvh: is a FIFO"), std::string::npos) << r.error().message;
  std::filesystem::create_symlink("/dev/zero", dir / "zero.csv");  // would never end
  r = read_file(dir / "zero.csv");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("zero.csv: is a character device"), std::string::npos) << r.error().message;
  EXPECT_FALSE(check_regular_file(dir / "zero.csv"));
}

TEST(Fs, ReadRefusesAFileOverTheLimitBeforeReading) {
  auto dir = engine::test::temp_dir();
  ASSERT_TRUE(write_file_atomic(dir / "big.bin", std::string(5000, 'x')));
  auto r = read_file(dir / "big.bin", 4096);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("5000 bytes, over the 4096-byte limit"), std::string::npos) << r.error().message;
  auto ok = read_file(dir / "big.bin", 5000);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->size(), 5000u);
}

TEST(Fs, AtomicWriteKeepsPermissionsAndReplacesALinkNotItsTarget) {
  auto dir = engine::test::temp_dir();
  ASSERT_TRUE(write_file_atomic(dir / "kept.txt", "old"));
  std::filesystem::permissions(dir / "kept.txt", std::filesystem::perms(0640));
  ASSERT_TRUE(write_file_atomic(dir / "kept.txt", "new"));
  EXPECT_EQ(std::filesystem::status(dir / "kept.txt").permissions(), std::filesystem::perms(0640));
  // the output name is a link to another file: the link is replaced, the other file is untouched
  ASSERT_TRUE(write_file_atomic(dir / "victim.txt", "precious"));
  std::filesystem::create_symlink(dir / "victim.txt", dir / "out.txt");
  ASSERT_TRUE(write_file_atomic(dir / "out.txt", "result"));
  EXPECT_EQ(*read_file(dir / "victim.txt"), "precious");
  EXPECT_EQ(*read_file(dir / "out.txt"), "result");
  EXPECT_FALSE(std::filesystem::is_symlink(dir / "out.txt"));
  // a folder or a device is never replaced
  std::filesystem::create_directory(dir / "folder");
  auto s = write_file_atomic(dir / "folder", "x");
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("is a directory"), std::string::npos);
  EXPECT_TRUE(std::filesystem::is_directory(dir / "folder"));
  EXPECT_EQ(entries(dir), 4u);  // kept, victim, out, folder: no temp file
}

TEST(Fs, AFailedWriteLeavesTheOldFileAndNoTempFile) {
  auto dir = engine::test::temp_dir();
  ASSERT_TRUE(write_file_atomic(dir / "index.bin", "the good index"));
  // a full disk, in a child process: a file size limit makes the write fail part way (EFBIG)
  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim {1024, 1024};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    auto st = write_file_atomic(dir / "index.bin", std::string(1 << 20, 'y'));
    std::_Exit(!st && st.error().message.find("index.bin: write failed") != std::string::npos &&
                       st.error().message.find("old file is unchanged") != std::string::npos
                   ? 0
                   : 3);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the write did not fail with the expected message";
  EXPECT_EQ(*read_file(dir / "index.bin"), "the good index");
  EXPECT_EQ(entries(dir), 1u);
}

TEST(Fs, SameFileThroughHardAndSymbolicLinks) {
  auto dir = engine::test::temp_dir();
  ASSERT_TRUE(write_file_atomic(dir / "a.bvh", "x"));
  std::filesystem::create_hard_link(dir / "a.bvh", dir / "hard.bvh");
  std::filesystem::create_symlink(dir / "a.bvh", dir / "soft.bvh");
  ASSERT_TRUE(write_file_atomic(dir / "b.bvh", "x"));
  EXPECT_TRUE(same_file(dir / "a.bvh", dir / "hard.bvh"));
  EXPECT_TRUE(same_file(dir / "soft.bvh", dir / "a.bvh"));
  EXPECT_TRUE(same_file(dir / "." / "a.bvh", dir / "a.bvh"));
  EXPECT_FALSE(same_file(dir / "a.bvh", dir / "b.bvh"));
  EXPECT_FALSE(same_file(dir / "a.bvh", dir / "missing.bvh"));
  const std::filesystem::path inputs[] = {dir / "b.bvh", dir / "hard.bvh"};
  auto s = refuse_output_over_input(dir / "soft.bvh", inputs, "--out");
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("--out"), std::string::npos);
  EXPECT_NE(s.error().message.find("hard.bvh"), std::string::npos);
  EXPECT_TRUE(refuse_output_over_input(dir / "new.bvh", inputs));
}

// write_all goes through a pipe's short writes: 1 MiB into a 64 KiB pipe comes out whole and in
// order on the other end; a descriptor that cannot be written gives its errno, not a success.
TEST(Fs, WriteAllDeliversEveryByteThroughShortWritesAndNamesTheFailure) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::string bytes(std::size_t(1) << 20, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = char((i * 131 + i / 4096) & 0xff);
  std::string received;
  std::thread reader([&] {
    char buf[4096];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) received.append(buf, std::size_t(n));
  });
  const std::error_code err = write_all(fds[1], bytes);
  ::close(fds[1]);
  reader.join();
  ::close(fds[0]);
  EXPECT_FALSE(err) << err.message();
  EXPECT_EQ(received.size(), bytes.size());
  EXPECT_TRUE(received == bytes);

  const int read_only = ::open("/dev/null", O_RDONLY);
  ASSERT_GE(read_only, 0);
  const std::error_code bad = write_all(read_only, "x");
  ::close(read_only);
  EXPECT_EQ(bad.value(), EBADF);
  EXPECT_FALSE(write_all(read_only, ""));  // nothing to write: nothing is tried
}

// found by a sweep (2026-12-25): an --out that was a link to nothing said "cannot make the
// folder: File exists" in one demo and gave no reason in another
TEST(Fs, AnOutputFolderIsMadeOrTheReasonItCannotBeIsGiven) {
  const auto dir = engine::test::temp_dir();
  EXPECT_TRUE(engine::core::output_folder_make(dir / "a" / "b", "--out"));
  EXPECT_TRUE(std::filesystem::is_directory(dir / "a" / "b"));
  EXPECT_TRUE(engine::core::output_folder_make(dir / "a" / "b", "--out"));  // there already
  std::filesystem::create_symlink(dir / "nothing", dir / "dangling");
  auto dangling = engine::core::output_folder_make(dir / "dangling", "--out");
  ASSERT_FALSE(dangling);
  EXPECT_NE(dangling.error().message.find("--out " + (dir / "dangling").string() + ": cannot make the folder: it is a link to " +
                                          (dir / "nothing").string() + ", which is not a folder"),
            std::string::npos)
      << dangling.error().message;
  ASSERT_TRUE(engine::core::write_file_atomic(dir / "file", "x"));
  auto file = engine::core::output_folder_make(dir / "file", "--out");
  ASSERT_FALSE(file);
  EXPECT_NE(file.error().message.find("a file has that name"), std::string::npos) << file.error().message;
  auto under = engine::core::output_folder_make(dir / "file" / "sub", "--out");
  ASSERT_FALSE(under);
  EXPECT_NE(under.error().message.find("cannot make the folder: Not a directory"), std::string::npos) << under.error().message;
}
