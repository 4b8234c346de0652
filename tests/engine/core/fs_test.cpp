#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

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
