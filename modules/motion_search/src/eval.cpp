#include <motion_search/eval.hpp>
#include <motion_search/retriever.hpp>

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>

namespace motion_search {
namespace {

using J = BodyJoint;

std::vector<J> part_joints(Part p) {
  switch (p) {
    case Part::head: return {J::head};
    case Part::torso: return {J::torso};
    case Part::left_arm: return {J::left_elbow, J::left_hand};
    case Part::right_arm: return {J::right_elbow, J::right_hand};
    case Part::left_leg: return {J::left_knee, J::left_foot};
    case Part::right_leg: return {J::right_knee, J::right_foot};
  }
  return {};
}

// The rows of the table: a retrieval backend by name and how it is asked.
struct Method {
  const char* label;
  std::string_view retriever;
  void (*ask)(QueryOptions&);
};
const std::array<Method, 6> kMethodTable = {{
    {"forest (weighted, label-ranked)", "forest", [](QueryOptions&) {}},
    {"forest (weighted, clip-ranked)", "forest", [](QueryOptions& o) { o.rank = RankMode::clip; }},
    {"forest (unweighted baseline)", "forest", [](QueryOptions& o) { o.vote.weighted = false; }},
    {"forest (paper's missing rule)", "forest", [](QueryOptions& o) { o.vote.missing = MissingRule::paper; }},
    {"kNN on window features", "knn", [](QueryOptions&) {}},
    {"DTW on per-frame features", "dtw", [](QueryOptions&) {}},
}};
constexpr std::size_t kMethods = kMethodTable.size();

// One fold's backends by name (dtw only when asked for).
struct Backends {
  std::map<std::string_view, std::unique_ptr<Retriever>> by_name;
  const Retriever* find(std::string_view n) const {
    auto it = by_name.find(n);
    return it == by_name.end() ? nullptr : it->second.get();
  }
};
engine::core::Result<Backends> make_backends(std::shared_ptr<const MotionIndex> index, const std::vector<ClipSource>& db,
                                             bool dtw) {
  Backends b;
  for (std::string_view name : retriever_names()) {
    if (name == "dtw" && !dtw) continue;
    auto r = retriever_make(name, index, &db);
    if (!r) return engine::core::unexpected(r.error());
    b.by_name.emplace(name, std::move(*r));
  }
  return b;
}

struct Tally {
  double top1 = 0, top5 = 0, n = 0, us = 0;
  std::map<std::string, std::pair<double, double>> per_label;  ///< label -> (top-1 hits, queries)
};

}  // namespace

void force_part_missing(std::vector<BodyFrame>& frames, Part part, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> garbage(-50.0f, 50.0f);
  for (auto& f : frames)
    for (J j : part_joints(part)) {
      f.confidence[std::size_t(j)] = 0.0f;
      f.positions[std::size_t(j)] = glm::vec3(garbage(rng), garbage(rng), garbage(rng));
    }
}

std::string EvalReport::table() const {
  std::string out = fmt::format("{} queries over {} folds ({} more skipped: their label is not in that fold's database)\n",
                                queries, folds, unanswerable);
  out += fmt::format("{:<32} {:>7} {:>7}   {:>7} {:>7}   {:>10}\n", "method", "top-1", "top-5", "top-1*", "top-5*", "query us");
  for (const auto& m : methods)
    out += fmt::format("{:<32} {:>7.3f} {:>7.3f}   {:>7.3f} {:>7.3f}   {:>10.1f}\n", m.method, m.top1, m.top5, m.top1_missing,
                       m.top5_missing, m.mean_query_us);
  out += "* with one limb forced missing (confidence 0, garbage positions)\n";
  return out;
}

engine::core::Result<EvalReport> evaluate(const std::vector<ClipSource>& sources, const IndexSettings& settings,
                                          const EvalOptions& options) {
  std::set<std::string> subjects;
  for (const auto& s : sources)
    if (!s.subject.empty() && s.subject != "n/a" && s.subject.rfind("unknown", 0) != 0) subjects.insert(s.subject);
  if (subjects.size() < 2 && options.real_queries.empty())
    return engine::core::fail(engine::core::ErrorCode::invalid_argument,
                              "eval: need clips of at least two subjects (labels.csv 'subject' column) or real query streams");
  std::array<std::array<Tally, 2>, kMethods> tally{};
  EvalReport report;
  std::mt19937_64 rng(options.seed);

  auto run_query = [&](const MotionIndex& index, const Backends& backends, const std::vector<BodyFrame>& frames,
                       const std::string& expected, double start, int missing) {
    // a label the database does not hold cannot be retrieved: such a query measures nothing
    bool answerable = false;
    for (const auto& c : index.clips) answerable = answerable || c.label == expected;
    if (!answerable) {
      if (missing == 0) ++report.unanswerable;
      return;
    }
    QueryOptions qo;
    qo.top = 5;
    qo.level_sensor = options.level_sensor;
    std::vector<BodyFrame> levelled;
    auto qf = query_features(index, frames, start, qo, nullptr, nullptr, &levelled);
    if (!qf) return;
    // DTW aligns the frames of the same window as the others
    const auto win = query_window(*qf, frames, levelled);
    for (std::size_t m = 0; m < kMethods; ++m) {
      const Retriever* r = backends.find(kMethodTable[m].retriever);
      if (!r) continue;
      if (kMethodTable[m].retriever == "dtw" && !stream_body_height(win)) continue;
      QueryOptions o = qo;
      kMethodTable[m].ask(o);
      if (kMethodTable[m].retriever == "forest") {
        // a first, untimed ranking warms the caches, so the timing compares methods fairly
        [[maybe_unused]] const QueryResult warm = r->rank(*qf, win, o);
      }
      auto t0 = std::chrono::steady_clock::now();
      auto result = r->rank(*qf, win, o);
      double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      auto& t = tally[m][std::size_t(missing)];
      t.n += 1;
      t.us += us;
      t.per_label[expected].second += 1;
      for (std::size_t k = 0; k < result.ranking.size() && k < 5; ++k)
        if (index.clips[result.ranking[k].clip].label == expected) {
          t.top5 += 1;
          if (k == 0) t.top1 += 1, t.per_label[expected].first += 1;
          break;
        }
    }
    ++report.queries;
  };

  for (const auto& held : subjects) {
    std::vector<ClipSource> db, test;
    for (const auto& s : sources) (s.subject == held ? test : db).push_back(s);
    if (db.empty()) continue;
    if (options.log) options.log(fmt::format("fold: subject {} held out ({} database clips, {} query clips)", held, db.size(), test.size()));
    auto built = index_build(db, settings);
    if (!built) return engine::core::unexpected(built.error());
    auto index = std::make_shared<const MotionIndex>(std::move(*built));
    auto backends = make_backends(index, db, options.run_dtw);
    if (!backends) return engine::core::unexpected(backends.error());
    ++report.folds;
    for (std::size_t ti = 0; ti < test.size(); ++ti) {
      const auto& src = test[ti];
      auto clip = engine::anim::clip_resample(src.clip, settings.fps);
      auto mapping = engine::anim::body_map_auto(clip.skeleton);
      if (!mapping) continue;
      engine::anim::KinectSimOptions ko;
      ko.model = options.query_model;
      if (options.query_pitch_deg != 0) {
        ko.pitch_deg = options.query_pitch_deg;
        ko.sensor_height_m = 1.0 + ko.distance_m * std::tan(options.query_pitch_deg * std::numbers::pi / 180.0);
      }
      ko.seed = rng();
      ko.yaw_deg = std::uniform_real_distribution<double>(-30, 30)(rng);
      auto stream = engine::anim::kinect_simulate(clip, *mapping, ko);
      double dur = stream.duration_s();
      for (int q = 0; q < options.queries_per_clip; ++q) {
        double start = dur > settings.window_s ? std::uniform_real_distribution<double>(0, dur - settings.window_s)(rng) : 0.0;
        run_query(*index, *backends, stream.frames, src.label, start, 0);
        auto broken = stream.frames;
        force_part_missing(broken, options.missing_part, rng());
        run_query(*index, *backends, broken, src.label, start, 1);
      }
    }
  }
  if (!options.real_queries.empty()) {
    auto built = index_build(sources, settings);
    if (!built) return engine::core::unexpected(built.error());
    auto index = std::make_shared<const MotionIndex>(std::move(*built));
    auto backends = make_backends(index, sources, options.run_dtw);
    if (!backends) return engine::core::unexpected(backends.error());
    ++report.folds;
    for (const auto& s : options.real_queries) {
      std::string label = s.meta_value("label");
      double dur = s.duration_s();
      for (int q = 0; q < options.queries_per_clip; ++q) {
        double start = s.frames.front().time_s +
                       (dur > settings.window_s ? std::uniform_real_distribution<double>(0, dur - settings.window_s)(rng) : 0.0);
        run_query(*index, *backends, s.frames, label, start, 0);
        auto broken = s.frames;
        force_part_missing(broken, options.missing_part, rng());
        run_query(*index, *backends, broken, label, start, 1);
      }
    }
  }
  report.queries /= 2;
  for (std::size_t m = 0; m < kMethods; ++m) {
    if (kMethodTable[m].retriever == "dtw" && !options.run_dtw) continue;
    MethodScore ms;
    ms.method = kMethodTable[m].label;
    const auto& a = tally[std::size_t(m)][0];
    const auto& b = tally[std::size_t(m)][1];
    if (a.n > 0) ms.top1 = a.top1 / a.n, ms.top5 = a.top5 / a.n, ms.mean_query_us = a.us / a.n;
    for (const auto& [label, hits] : a.per_label) ms.macro_top1 += hits.first / hits.second;
    if (!a.per_label.empty()) ms.macro_top1 /= double(a.per_label.size());
    if (b.n > 0) ms.top1_missing = b.top1 / b.n, ms.top5_missing = b.top5 / b.n;
    report.methods.push_back(ms);
  }
  return report;
}

}  // namespace motion_search
