// The real protocol's error bars (RealSpread): the subject bootstrap resamples whole people within
// each dataset, so its interval reflects who was recorded, never the protocol's fixed dataset mix.
// Expected intervals are worked out by hand from the resampling's possible outcomes.

#include <motion_search/eval_real.hpp>

#include <gtest/gtest.h>

using namespace motion_search;

namespace {
SubjectHits person(const char* dataset, std::size_t windows, double top1, double top3) {
  SubjectHits s;
  s.dataset = dataset;
  s.windows = windows;
  s.top1 = top1;
  s.top3 = top3;
  return s;
}
// both ends of both intervals at one value each: every draw pooled the same score
void expect_no_interval(const RealSpread& sp, double top1, double top3) {
  EXPECT_DOUBLE_EQ(sp.top1_lo, top1);
  EXPECT_DOUBLE_EQ(sp.top1_hi, top1);
  EXPECT_DOUBLE_EQ(sp.top3_lo, top3);
  EXPECT_DOUBLE_EQ(sp.top3_hi, top3);
}
}  // namespace

TEST(RealSpread, PeopleAlikeGiveNoInterval) {
  // three people who each find 6 of 10 windows first and 9 of 10 in the top 3, over 3 seeds
  std::vector<SubjectHits> people{person("a", 10, 18, 27), person("a", 10, 18, 27), person("a", 10, 18, 27)};
  RealSpread sp;
  subject_bootstrap(people, 3, 500, 7, sp);
  expect_no_interval(sp, 0.6, 0.9);
  EXPECT_EQ(sp.subjects, 3u);
  EXPECT_EQ(sp.draws, 500u);
}

TEST(RealSpread, TwoPeopleWhoDisagreeSpanEverythingBetweenThem) {
  // one finds everything, one nothing: a draw of two is both (1 in 4), both the other (1 in 4) or
  // one of each (0.5); 2000 draws put both extremes past the 2.5% tails
  std::vector<SubjectHits> people{person("a", 8, 8, 8), person("a", 8, 0, 0)};
  RealSpread sp;
  subject_bootstrap(people, 1, 2000, 11, sp);
  EXPECT_DOUBLE_EQ(sp.top1_lo, 0.0);
  EXPECT_DOUBLE_EQ(sp.top1_hi, 1.0);
}

TEST(RealSpread, EachDatasetKeepsItsOwnPeople) {
  // one person per dataset: resampled within its dataset, each draw holds both, so the pooled
  // score is always (10 + 0) / 20; resampled across datasets it would range from 0 to 1
  std::vector<SubjectHits> people{person("msr3d", 10, 10, 10), person("utkinect", 10, 0, 5)};
  RealSpread sp;
  subject_bootstrap(people, 1, 1000, 3, sp);
  expect_no_interval(sp, 0.5, 0.75);
}

TEST(RealSpread, SameSeedSameIntervalAndNoPeopleNoInterval) {
  std::vector<SubjectHits> people{person("a", 5, 1, 3), person("a", 7, 6, 7), person("a", 3, 0, 1), person("b", 9, 4, 8)};
  RealSpread first, again;
  subject_bootstrap(people, 1, 300, 5, first);
  subject_bootstrap(people, 1, 300, 5, again);
  EXPECT_EQ(first.top1_lo, again.top1_lo);
  EXPECT_EQ(first.top1_hi, again.top1_hi);
  EXPECT_LE(first.top1_lo, first.top1_hi);
  EXPECT_GE(first.top1_lo, 0.0);
  EXPECT_LE(first.top1_hi, 1.0);
  RealSpread none;
  subject_bootstrap({}, 1, 300, 5, none);
  EXPECT_EQ(none.subjects, 0u);
  EXPECT_EQ(none.top1_hi, 0.0);
}
