#include <engine/core/span2d.hpp>

#include <gtest/gtest.h>

#include <numeric>

using namespace engine::core;

TEST(Span2D, RowMajorIndexing) {
  std::vector<float> data(6);
  std::iota(data.begin(), data.end(), 0.0f);
  Span2D<float> s(data.data(), 2, 3);
  EXPECT_EQ(s.rows(), 2u);
  EXPECT_EQ(s.cols(), 3u);
  EXPECT_EQ(s(1, 2), 5.0f);
  EXPECT_EQ(s.row(1)[0], 3.0f);
  s(0, 1) = 42.0f;
  EXPECT_EQ(data[1], 42.0f);
}

TEST(Span2D, ConstConversionAndArray) {
  Array2D<int> a(3, 2, 1);
  a(2, 1) = 9;
  Span2D<const int> c = a;
  EXPECT_EQ(c(2, 1), 9);
  EXPECT_EQ(c.size(), 6u);
  int sum = 0;
  for (int v : c.flat()) sum += v;
  EXPECT_EQ(sum, 5 + 9);
}

#ifndef NDEBUG
TEST(Span2D, DebugBoundsCheck) {
  Array2D<int> a(2, 2);
  EXPECT_THROW((void)a(2, 0), FatalError);
  EXPECT_THROW((void)a.row(5), FatalError);
}
#endif
