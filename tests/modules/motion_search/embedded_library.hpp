#pragma once
// The embedded motion library as test fixtures, shared by the motion_search tests.

#include <motion_search/motion_index.hpp>

#include <engine/assets/body_stream_io.hpp>

#include "test_support.hpp"

#include <map>
#include <memory>
#include <string>

namespace motion_search::test_fixture {

inline std::filesystem::path library() { return engine::test::source_dir() / "assets" / "motion"; }

/// An index over every embedded clip (library defaults, `trees` trees), built once per tree count.
inline std::shared_ptr<const MotionIndex> embedded_index(int trees) {
  static std::map<int, std::shared_ptr<const MotionIndex>> built;
  auto& idx = built[trees];
  if (!idx) {
    IndexSettings s;
    s.forest.trees = trees;
    auto sources = load_clip_sources({library() / "clips"}, {}).value();
    idx = std::make_shared<const MotionIndex>(index_build(std::move(sources), s).value());
  }
  return idx;
}

/// The held-out performer's simulated Kinect stream of an action.
inline engine::anim::BodyStream stream(const std::string& cls) {
  return engine::assets::body_stream_load(library() / "streams" / ("p5_" + cls + ".csv")).value();
}

}  // namespace motion_search::test_fixture
