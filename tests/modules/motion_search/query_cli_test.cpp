// `mosearch query` with several streams: the index loaded once, one JSON line per stream in
// argument order, a bad stream reported as an error line naming the file (and on stderr as one
// `mosearch: error:` line) while the others still run, exit status 1 when any failed.

#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/kinect_datasets.hpp>
#include <motion_search/feature_layout.hpp>
#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <set>
#include <sstream>

using namespace engine;

namespace {

// Runs mosearch with an argument vector (no shell).
test::ToolRun mosearch(const std::vector<std::string>& args) { return test::run_tool(ENGINE_MOSEARCH, args); }

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

std::string streams(const char* name) { return (test::source_dir() / "assets" / "motion" / "streams" / name).string(); }

const std::string& index_file() {
  static std::string path = [] {
    auto dir = std::filesystem::temp_directory_path() / ("engine_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    auto p = (dir / "query_cli.idx").string();
    auto r = mosearch({"index", (test::source_dir() / "assets" / "motion" / "clips").string(), "--out", p, "--trees", "12"});
    EXPECT_EQ(r.rc, 0) << r.err;
    return p;
  }();
  return path;
}

void expect_readable_result(const nlohmann::json& j, const std::string& stream) {
  EXPECT_EQ(j["stream"], stream);
  ASSERT_TRUE(j.contains("results"));
  ASSERT_FALSE(j["results"].empty());
  EXPECT_GT(j["elapsed_us"].get<double>(), 0.0);
  for (const char* k : {"frames", "body_frames", "coverage", "body_fraction", "mean_joint_confidence", "height_m",
                        "sensor_tilt_deg", "levelled"})
    EXPECT_TRUE(j["usable"].contains(k)) << k;
  EXPECT_GT(j["usable"]["frames"].get<int>(), 0);
  EXPECT_GT(j["usable"]["height_m"].get<double>(), 1.0);
  double prev = 2.0;
  for (const auto& e : j["results"]) {
    EXPECT_LE(e["score"].get<double>(), prev);
    prev = e["score"].get<double>();
    EXPECT_GE(e["label_score"].get<double>() + 1e-12, e["clip_score"].get<double>());
    EXPECT_TRUE(e["score"] == e["label_score"] || e["score"] == e["clip_score"]);
  }
}

}  // namespace

TEST(MosearchQueryCli, SeveralStreamsOneJsonLineEachInArgumentOrder) {
  const auto kick = streams("p5_kick.csv"), bow = streams("p5_bow.csv"), wave = streams("p5_wave.csv");
  auto r = mosearch({"query", "--index", index_file(), kick, bow, wave, "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.err, "");
  auto ls = lines(r.out);
  ASSERT_EQ(ls.size(), 3u) << r.out;
  const std::vector<std::string> want{kick, bow, wave}, labels{"kick", "bow", "wave"};
  for (std::size_t i = 0; i < 3; ++i) {
    auto j = nlohmann::json::parse(ls[i]);
    expect_readable_result(j, want[i]);
    EXPECT_EQ(j["results"][0]["label"], labels[i]);
    // the batch answers as a run on that stream alone
    auto single = mosearch({"query", "--index", index_file(), want[i], "--json"});
    ASSERT_EQ(single.rc, 0) << single.err;
    auto s = nlohmann::json::parse(lines(single.out).at(0));
    ASSERT_EQ(s["results"].size(), j["results"].size());
    for (std::size_t k = 0; k < s["results"].size(); ++k) {
      EXPECT_EQ(s["results"][k]["clip"], j["results"][k]["clip"]);
      EXPECT_EQ(s["results"][k]["score"], j["results"][k]["score"]);
      EXPECT_EQ(s["results"][k]["offset_s"], j["results"][k]["offset_s"]);
    }
  }
}

TEST(MosearchQueryCli, ATiltedSensorsStreamIsLevelledUnlessAskedForAsRecorded) {
  // the held-out performer's kick as a sensor on a shelf sees it: turned 20 degrees about x
  auto s = assets::body_stream_load(streams("p5_kick.csv")).value();
  const float c = std::cos(20.0f * 3.14159265f / 180.0f), sn = std::sin(20.0f * 3.14159265f / 180.0f);
  for (auto& f : s.frames)
    for (auto& p : f.positions) p = glm::vec3(p.x, c * p.y + sn * p.z, c * p.z - sn * p.y);
  const auto dir = std::filesystem::temp_directory_path() / ("engine_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto tilted = (dir / "tilted_kick.csv").string();
  ASSERT_TRUE(assets::body_stream_save(tilted, s));
  auto r = mosearch({"query", "--index", index_file(), tilted, streams("p5_kick.csv"), "--json"});
  ASSERT_EQ(r.rc, 0) << r.err;
  auto out = lines(r.out);
  ASSERT_EQ(out.size(), 2u);
  const auto a = nlohmann::json::parse(out[0]), level = nlohmann::json::parse(out[1]);
  EXPECT_TRUE(a["usable"]["levelled"].get<bool>());
  EXPECT_NEAR(a["usable"]["sensor_tilt_deg"].get<double>(), 20.0, 5.0);
  EXPECT_FALSE(level["usable"]["levelled"].get<bool>());
  EXPECT_LT(level["usable"]["sensor_tilt_deg"].get<double>(), 10.0);
  EXPECT_EQ(a["results"][0]["label"], level["results"][0]["label"]);
  r = mosearch({"query", "--index", index_file(), tilted, "--json", "--as-recorded"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto raw = nlohmann::json::parse(lines(r.out).at(0));
  EXPECT_FALSE(raw["usable"]["levelled"].get<bool>());
  EXPECT_TRUE(raw["usable"]["sensor_tilt_deg"].is_null());  // not measured
}

TEST(MosearchQueryCli, ABadStreamAmongSeveralIsAnErrorLineAndTheOthersStillRun) {
  const auto kick = streams("p5_kick.csv"), bow = streams("p5_bow.csv");
  const std::string missing = "/no/such/stream.csv";
  const std::string malformed = (test::source_dir() / "README.md").string();
  auto r = mosearch({"query", "--index", index_file(), kick, missing, bow, malformed, "--json"});
  EXPECT_EQ(r.rc, 1);
  auto ls = lines(r.out);
  ASSERT_EQ(ls.size(), 4u) << r.out;
  expect_readable_result(nlohmann::json::parse(ls[0]), kick);
  expect_readable_result(nlohmann::json::parse(ls[2]), bow);
  for (auto [line, file] : {std::pair{ls[1], missing}, std::pair{ls[3], malformed}}) {
    auto e = nlohmann::json::parse(line);
    EXPECT_EQ(e["stream"], file);
    EXPECT_FALSE(e.contains("results"));
    EXPECT_NE(e["error"].get<std::string>().find(file), std::string::npos) << e.dump();
  }
  auto errs = lines(r.err);
  ASSERT_EQ(errs.size(), 2u) << r.err;
  EXPECT_EQ(errs[0].rfind("mosearch: error: " + missing, 0), 0u) << errs[0];
  EXPECT_EQ(errs[1].rfind("mosearch: error: " + malformed, 0), 0u) << errs[1];
}

TEST(MosearchQueryCli, TextOutputPerStreamAndExitStatus) {
  const auto kick = streams("p5_kick.csv"), bow = streams("p5_bow.csv");
  auto ok = mosearch({"query", "--index", index_file(), kick, bow, "--top", "3"});
  ASSERT_EQ(ok.rc, 0) << ok.err;
  auto a = ok.out.find(kick), b = ok.out.find(bow);
  ASSERT_NE(a, std::string::npos) << ok.out;
  ASSERT_NE(b, std::string::npos) << ok.out;
  EXPECT_LT(a, b);
  EXPECT_NE(ok.out.find("label "), std::string::npos);
  auto bad = mosearch({"query", "--index", index_file(), "/no/such/stream.csv", kick});
  EXPECT_EQ(bad.rc, 1);
  EXPECT_EQ(lines(bad.err).size(), 1u) << bad.err;
  EXPECT_EQ(bad.err.rfind("mosearch: error: /no/such/stream.csv", 0), 0u) << bad.err;
  EXPECT_NE(bad.out.find(kick), std::string::npos) << "the good stream after the bad one still ran";
  // a bad index is one error and nothing else
  auto no_index = mosearch({"query", "--index", "/no/such.idx", kick, "--json"});
  EXPECT_EQ(no_index.rc, 1);
  EXPECT_EQ(no_index.out, "");
  EXPECT_EQ(no_index.err.rfind("mosearch: error: ", 0), 0u);
}

// --method: every backend answers the held-out performer's moves; the fused one lists each label
// once; a bad name and a time schedule for a backend that cannot use one are refused.
TEST(MosearchQueryCli, MethodChoosesTheBackend) {
  const auto kick = streams("p5_kick.csv"), wave = streams("p5_wave.csv");
  for (const char* method : {"forest", "knn", "forest+knn"}) {
    SCOPED_TRACE(method);
    auto r = mosearch({"query", "--index", index_file(), kick, wave, "--json", "--method", method, "--top", "4"});
    ASSERT_EQ(r.rc, 0) << r.err;
    auto ls = lines(r.out);
    ASSERT_EQ(ls.size(), 2u) << r.out;
    const std::vector<std::string> labels{"kick", "wave"};
    for (std::size_t i = 0; i < 2; ++i) {
      auto j = nlohmann::json::parse(ls[i]);
      ASSERT_FALSE(j["results"].empty());
      EXPECT_EQ(j["results"][0]["label"], labels[i]);
      if (std::string(method) == "forest+knn") {
        std::set<std::string> seen;
        for (const auto& e : j["results"]) EXPECT_TRUE(seen.insert(e["label"].get<std::string>()).second) << e["label"];
        EXPECT_EQ(j["results"].size(), 4u);
      }
    }
  }
  EXPECT_NE(mosearch({"query", "--index", index_file(), kick, "--method", "dtw"}).rc, 0);
  auto tc = mosearch({"query", "--index", index_file(), kick, "--method", "knn", "--time-confidence", "0-1=0"});
  EXPECT_EQ(tc.rc, 1);
  EXPECT_NE(tc.err.find("--time-confidence needs --method forest"), std::string::npos) << tc.err;
}

// `mosearch eval --method` picks the retriever of the real-sensor protocol; the other protocols
// say so instead of measuring the forest under another name.
TEST(MosearchQueryCli, EvalMethodIsTheRealProtocolsAndNamedWhereItDoesNotApply) {
  const auto clips = (test::source_dir() / "assets" / "motion" / "clips").string();
  auto loso = mosearch({"eval", clips, "--method", "knn", "--no-dtw"});
  EXPECT_EQ(loso.rc, 1);
  EXPECT_NE(loso.err.find("--method applies to --protocol real"), std::string::npos) << loso.err;
  auto steps = mosearch({"eval", clips, "--steps"});
  EXPECT_EQ(steps.rc, 1);
  EXPECT_NE(steps.err.find("--steps applies to --protocol real"), std::string::npos) << steps.err;
  auto both = mosearch({"eval", "--protocol", "real", "--steps", "--method", "knn", clips});
  EXPECT_EQ(both.rc, 1);
  EXPECT_NE(both.err.find("--method and --steps"), std::string::npos) << both.err;
  auto bogus = mosearch({"eval", "--protocol", "real", "--method", "bogus", clips});
  EXPECT_NE(bogus.rc, 0);
  EXPECT_NE(bogus.err.find("--method"), std::string::npos) << bogus.err;
}

namespace {
// A body stream written as MSR Action3D writes skeletons (20 lines of "x y z confidence" per frame,
// its own joint order, 15 fps; a file named *_skeleton3D.txt). Joints MSR has and NiTE has not
// (hip centre, wrists, ankles) get the torso's position.
std::string as_msr3d(const anim::BodyStream& s) {
  constexpr std::array<int, anim::kBodyJoints> msr_row = {19, 2, 0, 1, 7, 8, 11, 12, 3, 4, 5, 13, 14, 15, 16};  // per NiTE joint
  std::string out;
  for (std::size_t f = 0; f < s.frames.size(); f += 2) {  // 30 Hz to 15
    const auto& bf = s.frames[f];
    std::array<glm::vec4, 20> rows;
    rows.fill(glm::vec4(bf.positions[std::size_t(anim::BodyJoint::torso)], 1.0f));
    for (std::size_t j = 0; j < anim::kBodyJoints; ++j) rows[std::size_t(msr_row[j])] = glm::vec4(bf.positions[j], bf.confidence[j]);
    for (const auto& r : rows) out += fmt::format("{} {} {} {}\n", r.x, r.y, r.z, r.w);
  }
  return out;
}
}  // namespace

// A Kinect dataset's file is queried as it is: the same answers as its `mosearch convert` body
// stream, and a body stream whose name looks like a dataset's is still read as a body stream.
TEST(MosearchQueryCli, KinectDatasetFilesAreQueriedAsTheyAre) {
  const auto dir = test::temp_dir();
  auto kick = assets::body_stream_load(streams("p5_kick.csv"));
  ASSERT_TRUE(kick) << kick.error().message;
  const auto msr = dir / "a14_s05_e01_skeleton3D.txt";
  ASSERT_TRUE(core::write_file_atomic(msr, as_msr3d(*kick)));
  const auto converted = (dir / "converted.csv").string();
  auto conv = mosearch({"convert", msr.string(), "--out", converted});
  ASSERT_EQ(conv.rc, 0) << conv.err;
  auto direct = mosearch({"query", "--index", index_file(), msr.string(), "--json"});
  ASSERT_EQ(direct.rc, 0) << direct.err;
  auto via = mosearch({"query", "--index", index_file(), converted, "--json"});
  ASSERT_EQ(via.rc, 0) << via.err;
  auto a = nlohmann::json::parse(lines(direct.out).at(0)), b = nlohmann::json::parse(lines(via.out).at(0));
  EXPECT_EQ(a["results"], b["results"]);
  for (const char* k : {"start_s", "length_s"})  // the body stream's times are written to 6 decimals
    EXPECT_NEAR(a["window"][k].get<double>(), b["window"][k].get<double>(), 1e-5) << k;
  ASSERT_FALSE(a["results"].empty());
  EXPECT_EQ(a["results"][0]["label"], "kick");  // the performer's kick, read through MSR's joint order
  // a body stream of one's own named like an MSR file (but .csv) is a body stream
  std::filesystem::copy_file(streams("p5_kick.csv"), dir / "my_skeleton.csv");
  auto own = mosearch({"query", "--index", index_file(), (dir / "my_skeleton.csv").string()});
  EXPECT_EQ(own.rc, 0) << own.err;
  // and `inspect` describes a recording (a dataset's file or a body stream): its frames, rate,
  // the body's height and confidences, computed here from the stream itself
  auto ins = mosearch({"inspect", msr.string(), "--json"});
  ASSERT_EQ(ins.rc, 0) << ins.err;
  auto info = nlohmann::json::parse(ins.out);
  EXPECT_TRUE(info["recording"].get<bool>());
  auto from_msr = assets::msr3d_load(msr);
  ASSERT_TRUE(from_msr) << from_msr.error().message;
  EXPECT_EQ(info["frames"].get<std::size_t>(), from_msr->frames.size());
  EXPECT_NEAR(info["fps"].get<double>(), 15.0, 1e-6);  // MSR Action3D's rate, whatever the stream it came from
  EXPECT_NEAR(info["height_m"].get<double>(), motion_search::body_scale_estimate(from_msr->frames).value().height, 1e-6);
  double head = 0;
  for (const auto& f : from_msr->frames) head += f.confidence[0];
  EXPECT_NEAR(info["mean_joint_confidence"]["head"].get<double>(), head / double(from_msr->frames.size()), 1e-6);
  auto text = mosearch({"inspect", streams("p5_kick.csv")});
  ASSERT_EQ(text.rc, 0) << text.err;
  EXPECT_NE(text.out.find(fmt::format("recording of tracked bodies: {} frames", kick->frames.size())), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("label: kick"), std::string::npos) << text.out;
}

// The default window (the last T seconds) ends at the last frame with a body: a recording whose
// last second holds nobody (the performer walked off) is answered as if it ended where they did.
TEST(MosearchQueryCli, TheDefaultWindowEndsWithTheLastBody) {
  const auto dir = test::temp_dir();
  auto kick = assets::body_stream_load(streams("p5_kick.csv"));
  ASSERT_TRUE(kick) << kick.error().message;
  auto left = *kick;
  const double dt = kick->frames[1].time_s - kick->frames[0].time_s;
  for (int i = 1; i <= 45; ++i) {
    anim::BodyFrame empty = kick->frames.back();
    empty.time_s += dt * i;
    empty.confidence.fill(0.0f);
    left.frames.push_back(empty);
  }
  const auto file = (dir / "walked_off.csv").string();
  ASSERT_TRUE(assets::body_stream_save(file, left));
  auto a = mosearch({"query", "--index", index_file(), file, "--json"});
  auto b = mosearch({"query", "--index", index_file(), streams("p5_kick.csv"), "--json"});
  ASSERT_EQ(a.rc, 0) << a.err;
  ASSERT_EQ(b.rc, 0) << b.err;
  auto ja = nlohmann::json::parse(lines(a.out).at(0)), jb = nlohmann::json::parse(lines(b.out).at(0));
  EXPECT_EQ(ja["window"], jb["window"]);
  EXPECT_EQ(ja["results"], jb["results"]);
  EXPECT_EQ(ja["usable"]["body_frames"], ja["usable"]["frames"]);
  // nobody at all: said of the whole recording, not of a window
  auto nobody = left;
  for (auto& f : nobody.frames) f.confidence.fill(0.0f);
  const auto empty_file = (dir / "nobody.csv").string();
  ASSERT_TRUE(assets::body_stream_save(empty_file, nobody));
  auto n = mosearch({"query", "--index", index_file(), empty_file});
  EXPECT_EQ(n.rc, 1);
  EXPECT_NE(n.err.find("nobody.csv: no body in any of its " + std::to_string(nobody.frames.size()) + " frames"), std::string::npos) << n.err;
}

// kNN's results say where in each clip its nearest window starts, and its label's score (that of
// the label's nearest clip), as the forest's do; they were 0 for every result.
TEST(MosearchQueryCli, KnnResultsCarryTheirWindowsStartAndTheirLabelsScore) {
  auto r = mosearch({"query", "--index", index_file(), streams("p5_kick.csv"), "--json", "--method", "knn", "--top", "10"});
  ASSERT_EQ(r.rc, 0) << r.err;
  auto j = nlohmann::json::parse(lines(r.out).at(0));
  ASSERT_EQ(j["results"].size(), 10u);
  std::set<std::string> seen;
  bool some_offset = false;
  for (const auto& e : j["results"]) {
    const double label = e["label_score"].get<double>(), clip = e["clip_score"].get<double>();
    EXPECT_GT(label, 0.0);
    EXPECT_GE(label, clip);
    if (seen.insert(e["label"].get<std::string>()).second) {
      EXPECT_EQ(label, e["score"].get<double>()) << e;  // the label's nearest clip
    }
    some_offset |= e["offset_s"].get<double>() > 0.0;
    EXPECT_GE(e["offset_s"].get<double>(), 0.0);
  }
  EXPECT_TRUE(some_offset) << "every nearest window at the start of its clip: " << j["results"];
}
