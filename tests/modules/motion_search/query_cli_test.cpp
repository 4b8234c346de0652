// `mosearch query` with several streams: the index loaded once, one JSON line per stream in
// argument order, a bad stream reported as an error line naming the file (and on stderr as one
// `mosearch: error:` line) while the others still run, exit status 1 when any failed.

#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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
  for (const char* k : {"frames", "body_frames", "coverage", "body_fraction", "mean_joint_confidence", "height_m"})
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
