// Retrieval quality on the real mocap in ../shared/data: leave-one-subject-out over CMU, Bandai
// and DeepMimic clips with Kinect-degraded queries from held-out performers; the table is printed
// (the figures in docs/BENCHMARKS.md). Slow; labelled `slow` and `data`.

#include <motion_search/eval.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace motion_search;
namespace test = engine::test;

TEST(RealDataEval, LeaveOneSubjectOut) {
  ENGINE_REQUIRE_DATA(dir, "cmu_bvh_mb");
  std::vector<std::filesystem::path> inputs;
  for (const char* sub : {"cmu_bvh_mb", "cmu_bvh_daz", "cmu_bvh_asfnames", "bandai_namco_motion",
                          "deepmimic_motions/motions", "cmu_bvh_more"})
    if (std::filesystem::exists(test::data_dir() / sub)) inputs.push_back(test::data_dir() / sub);
    else test::report_partial_skip((test::data_dir() / sub).string() + " is absent: the evaluation runs without it");
  auto sources = load_clip_sources(inputs, {});
  ASSERT_TRUE(sources) << sources.error().message;
  IndexSettings st;
  EvalOptions o;
  o.run_dtw = false;
  auto report = evaluate(*sources, st, o);
  ASSERT_TRUE(report) << report.error().message;
  std::printf("%s", report->table().c_str());
  ASSERT_GE(report->methods.size(), 5u);
  const auto& weighted = report->methods[0];  // label-ranked, both-children rule
  const auto& paper_rule = report->methods[3];
  EXPECT_GE(weighted.top1, 0.55);
  EXPECT_GE(weighted.top5, 0.90);
  // with a limb missing, our rule keeps more of the answers than the paper's
  EXPECT_GE(weighted.top5_missing, paper_rule.top5_missing);
  EXPECT_GE(weighted.top1_missing, paper_rule.top1_missing);
}
