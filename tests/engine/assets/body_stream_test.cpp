#include <engine/assets/body_stream_io.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace engine;

namespace {
anim::BodyStream sample_stream() {
  anim::BodyStream s;
  s.set_meta("source", "test");
  s.set_meta("fps", "30");
  for (int f = 0; f < 3; ++f) {
    anim::BodyFrame fr;
    fr.time_s = f / 30.0;
    for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
      fr.positions[j] = glm::vec3(0.1f * float(j), 1.0f + 0.01f * float(f), 2.5f);
      fr.confidence[j] = 1.0f;
    }
    fr.confidence[6] = 0.5f;
    fr.confidence[7] = 0.0f;
    fr.positions[7] = glm::vec3(NAN);
    fr.weight = f == 1 ? 0.25f : 1.0f;
    s.frames.push_back(fr);
  }
  return s;
}
std::string header() {
  std::string h = "time";
  for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
    std::string n(anim::body_joint_name(j));
    h += "," + n + "_x," + n + "_y," + n + "_z," + n + "_c";
  }
  return h;
}
std::string row(double t, const std::string& c = "1", const std::string& x = "0.5") {
  std::string r = std::to_string(t);
  for (std::size_t j = 0; j < anim::kBodyJoints; ++j) r += "," + x + ",1.0,2.0," + c;
  return r;
}
}  // namespace

TEST(BodyStream, WriteReadRoundTrip) {
  auto s = sample_stream();
  auto dir = test::temp_dir();
  ASSERT_TRUE(assets::body_stream_save(dir / "s.csv", s));
  auto back = assets::body_stream_load(dir / "s.csv");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->frames.size(), 3u);
  EXPECT_EQ(back->meta_value("source"), "test");
  for (std::size_t f = 0; f < 3; ++f) {
    EXPECT_NEAR(back->frames[f].time_s, s.frames[f].time_s, 1e-6);
    EXPECT_FLOAT_EQ(back->frames[f].weight, s.frames[f].weight);
    EXPECT_FLOAT_EQ(back->frames[f].confidence[6], 0.5f);
    EXPECT_FLOAT_EQ(back->frames[f].confidence[7], 0.0f);
    EXPECT_TRUE(std::isnan(back->frames[f].positions[7].x));
    EXPECT_NEAR(back->frames[f].positions[3].x, 0.3f, 1e-5f);
  }
}

TEST(BodyStream, ColumnsByNameCommentsAnywhereCrlfNoWeight) {
  // swap the first two columns' order in the header and data, add comments and CRLF
  std::string h = header();
  std::string text = "# source: sensor\r\n" + h + "\r\n# a comment between rows\r\n" + row(0.0) + "\r\n" + row(0.1) + "\r\n";
  auto s = assets::body_stream_parse(text, "x.csv");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->frames.size(), 2u);
  EXPECT_FLOAT_EQ(s->frames[0].weight, 1.0f);  // absent weight column
  EXPECT_EQ(s->meta_value("source"), "sensor");
  // reordered columns: put time last
  std::string h2 = h.substr(5) + ",time";
  std::string r2 = row(0.0).substr(row(0.0).find(',') + 1) + ",0.0";
  auto s2 = assets::body_stream_parse(h2 + "\n" + r2 + "\n", "y.csv");
  ASSERT_TRUE(s2) << s2.error().message;
  EXPECT_FLOAT_EQ(s2->frames[0].positions[0].x, 0.5f);
}

TEST(BodyStream, MissingJointIgnoresWhateverItHolds) {
  std::string text = header() + "\n" + row(0.0, "0", "garbage") + "\n";
  auto s = assets::body_stream_parse(text, "x.csv");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_FLOAT_EQ(s->frames[0].confidence[0], 0.0f);
}

TEST(BodyStream, ErrorsNameFileAndLine) {
  struct Case {
    std::string text, expect;
  };
  std::string h = header();
  std::vector<Case> cases = {
      {"", "no header"},
      {"# only comments\n", "no header"},
      {h.substr(0, h.rfind(',')) + "\n", "missing column 'right_foot_c'"},
      {"a,b\n1,2\n", "missing column 'time'"},
      {h + "\n" + row(0.0) + "\n" + row(0.0) + "\n", "x.csv:3: time"},
      {h + "\n" + row(0.1) + "\n" + row(0.05) + "\n", "does not increase"},
      {h + "\n" + row(0.0, "1.5") + "\n", "outside [0, 1]"},
      {h + "\n" + row(0.0, "1", "abc") + "\n", "not a finite number"},
      {h + "\n" + row(0.0, "1", "nan") + "\n", "not a finite number"},
      {h + "\n" + row(0.0) + ",7\n", "x.csv:2: expected 61 fields, found 62"},
      {h + ",weight\n" + row(0.0) + ",2\n", "weight 2 is outside"},
  };
  for (const auto& c : cases) {
    auto r = assets::body_stream_parse(c.text, "x.csv");
    ASSERT_FALSE(r) << "accepted: " << c.expect;
    EXPECT_NE(r.error().message.find(c.expect), std::string::npos) << r.error().message;
  }
}

// found by a hostile-input sweep (2026-12-25): a file a Windows spreadsheet saved (UTF-8 with a
// byte-order mark) gave "missing column 'time'", and a joint's column given twice was read from
// its last copy without a word
TEST(BodyStream, ByteOrderMarkIsSkippedAndARepeatedColumnIsRefused) {
  const std::string h = header();
  auto bom = assets::body_stream_parse("\xEF\xBB\xBF" + h + "\n" + row(0.0) + "\n" + row(0.1) + "\n", "bom.csv");
  ASSERT_TRUE(bom) << bom.error().message;
  EXPECT_EQ(bom->frames.size(), 2u);
  EXPECT_FLOAT_EQ(bom->frames[1].positions[0].x, 0.5f);
  // head_y again at the end: which is the head's height?
  auto twice = assets::body_stream_parse("# fps: 30\n" + h + ",head_y\n" + row(0.0) + ",9\n", "twice.csv");
  ASSERT_FALSE(twice);
  EXPECT_NE(twice.error().message.find("twice.csv:2: column 'head_y' appears twice (columns 3 and 62)"), std::string::npos)
      << twice.error().message;
  auto time_twice = assets::body_stream_parse("time," + h + "\n", "t.csv");
  ASSERT_FALSE(time_twice);
  EXPECT_NE(time_twice.error().message.find("column 'time' appears twice"), std::string::npos) << time_twice.error().message;
  // a column the reader does not use may repeat (a writer's own notes)
  auto notes = assets::body_stream_parse(h + ",note,note\n" + row(0.0) + ",a,b\n", "notes.csv");
  EXPECT_TRUE(notes) << notes.error().message;
}

// found while fuzzing the reader (docs/RELIABILITY.md, "Fuzzing"): a field of binary garbage was
// copied whole into the message; comments' keys and values are kept as printable names
TEST(BodyStreamFuzz, BinaryFieldIsQuotedShortAndPrintable) {
  std::string junk(3000, '\x02');
  junk[0] = '\xc3';  // a UTF-8 lead byte without its continuation
  auto r = assets::body_stream_parse(header() + "\n" + row(0.0, "1", junk) + "\n", "x.csv");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("x.csv:2: head_x '\\xc3\\x02\\x02"), std::string::npos) << r.error().message;
  EXPECT_LE(r.error().message.size(), 300u);
  for (char c : r.error().message) EXPECT_GE(static_cast<unsigned char>(c), 0x20);
  auto s = assets::body_stream_parse("# sou\x7f" "rce: caf\xe9\n" + header() + "\n" + row(0.0) + "\n", "x.csv");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->meta_value("sou\\x7frce"), "caf\\xe9");
}
