// A CSV field as others' readers (RFC 4180) expect it.

#include <engine/core/text.hpp>

#include <gtest/gtest.h>

using engine::core::csv_field;

TEST(CsvField, PlainTextStaysAsItIs) {
  EXPECT_EQ(csv_field("humanoid.glb x0.65"), "humanoid.glb x0.65");
  EXPECT_EQ(csv_field(""), "");
}

TEST(CsvField, CommasQuotesAndLineBreaksAreQuoted) {
  EXPECT_EQ(csv_field("pick up, throw"), "\"pick up, throw\"");
  EXPECT_EQ(csv_field("a \"high\" throw"), "\"a \"\"high\"\" throw\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("cr\r"), "\"cr\r\"");
}

TEST(Text, CountedMatchesTheNounToTheCount) {
  EXPECT_EQ(engine::core::counted(0, "clip"), "0 clips");
  EXPECT_EQ(engine::core::counted(1, "clip"), "1 clip");
  EXPECT_EQ(engine::core::counted(2, "copy", "copies"), "2 copies");
  EXPECT_EQ(engine::core::counted(1, "copy", "copies"), "1 copy");
}
