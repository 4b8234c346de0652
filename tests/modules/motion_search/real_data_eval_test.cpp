// Retrieval quality on the real mocap in ../shared/data: leave-one-subject-out over the CMU
// MotionBuilder clips (Kinect-degraded queries from held-out performers), table printed. Slow.

#include <motion_search/eval.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace motion_search;

TEST(RealDataEval, CmuLeaveOneSubjectOut) {
  ENGINE_REQUIRE_DATA(dir, "cmu_bvh_mb");
  auto sources = load_clip_sources({dir}, {});
  ASSERT_TRUE(sources) << sources.error().message;
  IndexSettings st;
  st.forest.trees = 64;
  EvalOptions o;
  o.queries_per_clip = 3;
  o.run_dtw = false;
  auto report = evaluate(*sources, st, o);
  ASSERT_TRUE(report) << report.error().message;
  std::printf("%s", report->table().c_str());
  ASSERT_FALSE(report->methods.empty());
  // the weighted forest must beat chance by far (13 classes) and hold up with a limb missing
  EXPECT_GT(report->methods[0].top5, 0.5);
  EXPECT_GE(report->methods[0].top1_missing + 0.05, report->methods[2].top1_missing);  // weighted vs unweighted
}
