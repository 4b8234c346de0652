#include <motion_search/eval_real.hpp>

#include <motion_search/retriever.hpp>
#include <motion_search/seeds.hpp>

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/assets/kinect_datasets.hpp>
#include <engine/assets/labels.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <sstream>

namespace motion_search {
namespace {

using engine::core::ErrorCode;
using engine::core::fail;

/// The subject bootstrap's draws and seed (RealSpread): fixed, so a table reproduces exactly.
constexpr std::size_t kBootstrapDraws = 2000;
constexpr std::uint64_t kBootstrapSeed = 20261225;
/// How long after an MSRC-12 tag (the moment the gesture should be recognised) its window ends.
constexpr double kMsrc12TagLead = 0.4;

long subject_number(const std::string& s) {
  long v = 0;
  bool any = false;
  for (char c : s)
    if (std::isdigit(static_cast<unsigned char>(c))) v = v * 10 + (c - '0'), any = true;
  return any ? v : -1;
}

/// Validation = the 1st, 3rd, ... subject of the dataset in id order.
std::set<std::string> validation_subjects(const std::set<std::string>& subjects) {
  std::vector<std::string> sorted(subjects.begin(), subjects.end());
  std::sort(sorted.begin(), sorted.end(), [](const std::string& a, const std::string& b) {
    return subject_number(a) < subject_number(b) || (subject_number(a) == subject_number(b) && a < b);
  });
  std::set<std::string> out;
  for (std::size_t i = 0; i < sorted.size(); i += 2) out.insert(sorted[i]);
  return out;
}

bool keep(RealSplit split, const std::set<std::string>& validation, const std::string& subject) {
  if (split == RealSplit::all) return true;
  return (validation.count(subject) > 0) == (split == RealSplit::validation);
}

// A dataset's labels.csv rows, each with a subject, and which subjects are the validation split;
// nullopt when the dataset is not there.
struct DatasetRows {
  std::vector<engine::assets::LabelRow> rows;
  std::set<std::string> validation;
};
engine::core::Result<std::optional<DatasetRows>> dataset_rows(const std::filesystem::path& csv) {
  std::error_code ec;
  if (!std::filesystem::exists(csv, ec)) return std::optional<DatasetRows>{};
  auto rows = engine::assets::labels_load(csv);
  if (!rows) return engine::core::unexpected(rows.error());
  DatasetRows out;
  std::set<std::string> subjects;
  for (const auto& r : *rows) {
    auto it = r.columns.find("subject");
    if (it == r.columns.end() || it->second.empty())
      return fail(ErrorCode::parse_error, "{}:{}: no 'subject' column (needed for the validation/test split)", csv.string(), r.line);
    subjects.insert(it->second);
  }
  out.rows = std::move(*rows);
  out.validation = validation_subjects(subjects);
  return std::optional<DatasetRows>(std::move(out));
}

// Rank (0-based) of the first of a ranking's first `n` results that `hit` accepts; n if none.
template <typename Hit>
std::size_t first_hit(const std::vector<QueryResultEntry>& ranking, std::size_t n, Hit hit) {
  for (std::size_t k = 0; k < ranking.size() && k < n; ++k)
    if (hit(ranking[k])) return k;
  return n;
}

std::vector<BodyFrame> frames_between(const std::vector<BodyFrame>& frames, double a, double b) {
  std::vector<BodyFrame> out;
  for (const auto& f : frames)
    if (f.time_s >= a - 1e-9 && f.time_s <= b + 1e-9) out.push_back(f);
  return out;
}

}  // namespace

std::string_view real_split_name(RealSplit s) {
  return s == RealSplit::validation ? "validation" : s == RealSplit::test ? "test" : "all";
}

std::optional<RealSplit> real_split_parse(std::string_view s) {
  for (RealSplit r : {RealSplit::validation, RealSplit::test, RealSplit::all})
    if (real_split_name(r) == s) return r;
  return std::nullopt;
}

std::vector<std::filesystem::path> real_mocap_folders(const std::filesystem::path& data_dir) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (const char* d : {"cmu_bvh_mb", "cmu_bvh_daz", "cmu_bvh_asfnames", "cmu_bvh_more", "bandai_namco_motion",
                        "deepmimic_motions"})
    if (std::filesystem::is_directory(data_dir / d, ec)) out.push_back(data_dir / d);
  return out;
}

engine::core::Result<std::vector<RealWindow>> real_windows_load(const std::filesystem::path& data_dir, double window_s,
                                                                RealSplit split, std::size_t* skipped) {
  namespace fs = std::filesystem;
  std::vector<RealWindow> out;
  std::size_t skip = 0;
  const double T = window_s;

  auto utk = dataset_rows(data_dir / "utkinect_action3d" / "labels.csv");
  auto msr = dataset_rows(data_dir / "msr_action3d" / "labels.csv");
  auto msrc = dataset_rows(data_dir / "msrc12_kinect_gestures" / "labels.csv");
  for (const auto* d : {&utk, &msr, &msrc})
    if (!*d) return engine::core::unexpected(d->error());
  // UTKinect: one window per labelled segment.
  if (*utk) {
    std::set<std::string> files;
    for (const auto& r : (*utk)->rows) files.insert(r.file.string());
    const auto& val = (*utk)->validation;
    for (const auto& file : files) {
      auto s = engine::assets::utkinect_load(file);
      if (!s) return engine::core::unexpected(s.error());
      std::string subject = s->meta_value("subject");
      if (!keep(split, val, subject)) continue;
      const auto level = sensor_level_estimate(s->frames);
      for (const auto& [key, value] : s->meta) {
        if (key != "segment") continue;
        std::istringstream in(value);
        std::string label;
        double a = 0, b = 0;
        if (!(in >> label >> a >> b) || b <= a) continue;
        RealWindow w;
        w.dataset = "utkinect";
        w.subject = subject;
        w.label = label;
        w.file = fs::path(file).filename().string();
        w.frames = frames_between(s->frames, a, b);
        if (w.frames.empty()) continue;
        w.start_s = b - a > T ? 0.5 * (a + b) - 0.5 * T : w.frames.front().time_s;
        w.level = level;
        out.push_back(std::move(w));
      }
    }
  }
  // MSR Action3D: one window per sequence, centred.
  if (*msr) {
    const auto& val = (*msr)->validation;
    for (const auto& r : (*msr)->rows) {
      const std::string& subject = r.columns.at("subject");
      if (!keep(split, val, subject)) continue;
      if (auto z = r.columns.find("all_zero"); z != r.columns.end() && z->second == "1") {
        ++skip;  // a13_s09_e02 holds no skeleton at all
        continue;
      }
      auto s = engine::assets::msr3d_load(r.file);
      if (!s) return engine::core::unexpected(s.error());
      RealWindow w;
      w.dataset = "msr3d";
      w.subject = subject;
      w.label = r.label;
      w.file = r.file.filename().string();
      w.frames = std::move(s->frames);
      double d = w.frames.back().time_s - w.frames.front().time_s;
      w.start_s = w.frames.front().time_s + std::max(0.0, 0.5 * (d - T));
      w.level = sensor_level_estimate(w.frames);
      out.push_back(std::move(w));
    }
  }
  // MSRC-12: one window per gesture tag.
  if (*msrc) {
    const auto& val = (*msrc)->validation;
    for (const auto& r : (*msrc)->rows) {
      const std::string& subject = r.columns.at("subject");
      if (!keep(split, val, subject)) continue;
      auto s = engine::assets::msrc12_load(r.file);
      if (!s) return engine::core::unexpected(s.error());
      const auto level = sensor_level_estimate(s->frames);
      for (const auto& [key, value] : s->meta) {
        if (key != "tag") continue;
        double tag = std::atof(value.c_str());
        RealWindow w;
        w.dataset = "msrc12";
        w.subject = subject;
        w.label = r.label;
        w.file = r.file.filename().string();
        double b = tag + kMsrc12TagLead, a = std::max(s->frames.front().time_s, b - T);
        w.frames = frames_between(s->frames, a, b);
        if (w.frames.size() < 2) continue;
        w.start_s = w.frames.front().time_s;
        w.level = level;
        out.push_back(std::move(w));
      }
    }
  }
  // a window in which the sensor saw nobody (MSRC-12 P1_1_12A_p19 is empty from start to end)
  // holds nothing to retrieve with: it is left out and counted
  std::erase_if(out, [&](const RealWindow& w) {
    for (const auto& f : w.frames)
      if (f.time_s >= w.start_s && frame_has_body(f)) return false;
    ++skip;
    return true;
  });
  if (out.empty()) return fail(ErrorCode::not_found, "{}: no labelled Kinect recordings found", data_dir.string());
  if (skipped) *skipped = skip;
  return out;
}

std::vector<RealEvalConfig> real_eval_steps() {
  std::vector<RealEvalConfig> out;
  RealEvalConfig paper;
  paper.name = "the paper: 25 window means, plain bootstrap, paper's missing rule, clip-ranked";
  paper.settings.layout = Layout::paper;
  paper.settings.mirror = false;
  paper.settings.sensor_copies = 0;
  paper.settings.forest.balance_classes = false;
  paper.settings.balance_labels = false;
  paper.settings.on_the_spot = false;
  paper.query.rank = RankMode::clip;
  paper.query.vote.missing = MissingRule::paper;
  paper.query.level_sensor = false;  // frames as the sensor gave them
  out.push_back(paper);

  RealEvalConfig c = paper;
  c.name = "+ clip-balanced bootstrap, both-children rule, label ranking";
  c.settings.forest.balance_classes = true;
  c.query.rank = RankMode::label;
  c.query.vote.missing = MissingRule::both_children;
  out.push_back(c);

  c.name = "+ motion layout (spread, trend, speed)";
  c.settings.layout = Layout::motion;
  c.settings.balance_labels = false;
  out.push_back(c);

  c.name = "+ mirrored windows and one simulated-sensor copy (before this issue's work)";
  c.settings.mirror = true;
  c.settings.sensor_copies = 1;
  out.push_back(c);

  c.name = "+ limb-normalised layout with elbow and knee directions";
  c.settings.layout = Layout::limbs;
  out.push_back(c);

  {
    RealEvalConfig v = c;
    v.name = "(variant) on-the-spot copies of travelling clips";
    v.settings.on_the_spot = true;
    out.push_back(v);
  }

  {
    RealEvalConfig v = c;
    v.name = "(variant) label-balanced bootstrap";
    v.settings.balance_labels = true;
    out.push_back(v);
  }

  if (auto models = shipped_sensor_models()) {
    for (int copies : {2, 8}) {
      RealEvalConfig v = c;
      v.name = fmt::format("(variant) sensor copies from the hand-set simulator and {} fitted models, {} copies",
                           models->size(), copies);
      v.settings.sensor_models = *models;
      v.settings.sensor_copies = copies;
      out.push_back(v);
    }
  }

  {
    RealEvalConfig v = c;
    v.name = "(variant) unweighted: every confidence counts as 1";
    v.query.vote.weighted = false;
    out.push_back(v);
    v = c;
    v.name = "(variant) path weight: the least trusted test instead of the product";
    v.query.vote.path = PathWeight::minimum;
    out.push_back(v);
    v = c;
    v.name = "(variant) clip-ranked (the paper's order)";
    v.query.rank = RankMode::clip;
    out.push_back(v);
    v = c;
    v.name = "(variant) the paper's missing-joint rule";
    v.query.vote.missing = MissingRule::paper;
    out.push_back(v);
  }
  {
    RealEvalConfig v = c;
    v.name = "(variant) kNN on the same features";
    v.method = "knn";
    out.push_back(v);
  }

  c.name = "default (shipped): + one training copy through each fitted sensor model";
  c.settings = shipped_index_settings();
  c.query = QueryOptions{};
  {
    RealEvalConfig v = c;
    v.name = "(variant) the shipped index, forest and kNN label ranks fused";
    v.method = "forest+knn";
    out.push_back(v);
  }
  out.push_back(c);
  return out;
}

engine::core::Result<RealEvalReport> evaluate_real(const std::vector<ClipSource>& sources,
                                                   const std::vector<RealWindow>& windows,
                                                   const std::vector<RealEvalConfig>& configs, int seeds,
                                                   const std::function<void(const std::string&)>& log) {
  RealEvalReport report;
  report.seeds = std::max(1, seeds);
  std::map<std::string, std::size_t> clips_per_label;
  for (const auto& s : sources) ++clips_per_label[s.label];
  report.labels = clips_per_label.size();
  if (report.labels == 0) return fail(ErrorCode::invalid_argument, "eval: empty database");
  std::vector<const RealWindow*> answerable;
  for (const auto& w : windows) (clips_per_label.count(w.label) ? answerable.push_back(&w) : void(++report.outside_database));
  report.windows = answerable.size();
  for (const auto* w : answerable) report.tilted += w->level && w->level->applies;
  if (answerable.empty()) return fail(ErrorCode::invalid_argument, "eval: no real window's action is in the database");
  report.chance_top1 = 1.0 / double(report.labels);
  report.chance_top3 = std::min(1.0, 3.0 / double(report.labels));
  {
    std::vector<std::pair<std::size_t, std::string>> by_count;
    for (const auto& [l, n] : clips_per_label) by_count.emplace_back(n, l);
    std::stable_sort(by_count.begin(), by_count.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    double f1 = 0, f3 = 0;
    for (const auto* w : answerable) {
      f1 += by_count[0].second == w->label;
      for (std::size_t k = 0; k < 3 && k < by_count.size(); ++k) f3 += by_count[k].second == w->label;
    }
    report.frequency_top1 = f1 / double(answerable.size());
    report.frequency_top3 = f3 / double(answerable.size());
  }

  for (const auto& cfg : configs) {
    if (log) log(fmt::format("config: {}", cfg.name));
    RealEvalRow row;
    row.config = cfg.name;
    std::map<std::string, RealScore> ds, cls;
    std::map<std::string, SubjectHits> by_subject;  // dataset:subject
    std::vector<double> seed_top1, seed_top3;
    double us = 0;
    std::size_t timed = 0;
    for (int seed = 0; seed < std::max(1, seeds); ++seed) {
    double seed_hits1 = 0, seed_hits3 = 0;
    IndexSettings settings = cfg.settings;
    settings.forest.seed = cfg.settings.forest.seed + std::uint64_t(seed);
    auto built = index_build(sources, settings);
    if (!built) return engine::core::unexpected(built.error());
    auto index = std::make_shared<const MotionIndex>(std::move(*built));
    auto retriever = retriever_make(cfg.method, index, &sources);
    if (!retriever) return engine::core::unexpected(retriever.error());
    for (const auto* w : answerable) {
      QueryOptions qo = cfg.query;
      qo.top = std::max<std::size_t>(qo.top, 3);
      if (w->level) qo.sensor_level = &*w->level;  // the recording's vertical, as the engine module keeps a performer's
      auto t0 = std::chrono::steady_clock::now();
      auto r = retriever_query(**retriever, *index, w->frames, w->start_s, qo);
      us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      ++timed;
      std::size_t k = 3;  // rank of the first result with the true label (3: not in the top 3, or refused)
      if (!r) {
        ++row.refused;
        if (log) log(fmt::format("  refused {} {} {}: {}", w->dataset, w->file, w->label, r.error().message));
      } else {
        k = first_hit(r->ranking, 3, [&](const QueryResultEntry& e) { return index->clips[e.clip].label == w->label; });
      }
      const bool hit1 = k == 0, hit3 = k < 3;
      std::string answer = r && !r->ranking.empty() ? index->clips[r->ranking[0].clip].label : "(refused)";
      if (seed == 0) {
        RealAnswer a;
        a.window = w;
        a.rank = k;
        if (r) {
          for (std::size_t i = 0; i < r->ranking.size() && i < 3; ++i) a.top.push_back(index->clips[r->ranking[i].clip].label);
        } else {
          a.refusal = r.error().message;
        }
        row.answers.push_back(std::move(a));
      }
      ++row.confusion[w->label][answer];
      for (RealScore* s : {&row.all, &ds[w->dataset], &cls[w->label]}) {
        s->n += 1;
        s->top1 += hit1;
        s->top3 += hit3;
      }
      SubjectHits& sh = by_subject[w->dataset + ":" + w->subject];
      sh.dataset = w->dataset;
      if (seed == 0) ++sh.windows;
      sh.top1 += hit1, sh.top3 += hit3;
      seed_hits1 += hit1, seed_hits3 += hit3;
    }
    seed_top1.push_back(seed_hits1 / double(answerable.size()));
    seed_top3.push_back(seed_hits3 / double(answerable.size()));
    }
    row.spread.seed_top1_min = *std::min_element(seed_top1.begin(), seed_top1.end());
    row.spread.seed_top1_max = *std::max_element(seed_top1.begin(), seed_top1.end());
    row.spread.seed_top3_min = *std::min_element(seed_top3.begin(), seed_top3.end());
    row.spread.seed_top3_max = *std::max_element(seed_top3.begin(), seed_top3.end());
    {
      std::vector<SubjectHits> subjects;
      for (const auto& [name, sh] : by_subject) subjects.push_back(sh);
      subject_bootstrap(subjects, std::max(1, seeds), kBootstrapDraws, kBootstrapSeed, row.spread);
    }
    row.all.n /= std::size_t(std::max(1, seeds));
    for (auto& [name, sc] : ds) sc.n /= std::size_t(std::max(1, seeds));
    for (auto& [name, sc] : cls) sc.n /= std::size_t(std::max(1, seeds));
    row.refused = (row.refused + std::size_t(std::max(1, seeds)) - 1) / std::size_t(std::max(1, seeds));  // never rounds a refusal away
    auto finish = [&](RealScore& s) {
      if (s.n) s.top1 /= double(s.n * std::size_t(std::max(1, seeds))), s.top3 /= double(s.n * std::size_t(std::max(1, seeds)));
    };
    finish(row.all);
    for (auto& [name, s] : ds) s.name = name, finish(s), row.datasets.push_back(s);
    for (auto& [name, s] : cls) s.name = name, finish(s), row.classes.push_back(s), row.macro_top1 += s.top1;
    row.macro_top1 /= double(std::max<std::size_t>(1, row.classes.size()));
    row.mean_query_us = timed ? us / double(timed) : 0.0;
    if (log) log(fmt::format("  top-1 {:.3f} top-3 {:.3f} macro top-1 {:.3f} refused {}", row.all.top1, row.all.top3,
                             row.macro_top1, row.refused));
    report.rows.push_back(std::move(row));
  }
  return report;
}

void subject_bootstrap(std::span<const SubjectHits> subjects, int tries, std::size_t draws, std::uint64_t seed,
                       RealSpread& spread) {
  spread.subjects = subjects.size();
  spread.draws = draws;
  if (subjects.empty() || draws == 0 || tries < 1) return;
  std::map<std::string, std::vector<const SubjectHits*>> by_dataset;
  for (const auto& s : subjects) by_dataset[s.dataset].push_back(&s);
  std::mt19937_64 rng(seed);
  std::vector<double> t1, t3;
  t1.reserve(draws), t3.reserve(draws);
  for (std::size_t d = 0; d < draws; ++d) {
    double n = 0, h1 = 0, h3 = 0;
    for (const auto& [dataset, people] : by_dataset) {
      std::uniform_int_distribution<std::size_t> pick(0, people.size() - 1);
      for (std::size_t k = 0; k < people.size(); ++k) {
        const SubjectHits& s = *people[pick(rng)];
        n += double(s.windows) * double(tries), h1 += s.top1, h3 += s.top3;
      }
    }
    t1.push_back(n > 0 ? h1 / n : 0.0);
    t3.push_back(n > 0 ? h3 / n : 0.0);
  }
  std::sort(t1.begin(), t1.end());
  std::sort(t3.begin(), t3.end());
  // the draws at 2.5% and 97.5% of the way through the sorted list
  const auto at = [&](const std::vector<double>& v, double q) { return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))]; };
  spread.top1_lo = at(t1, 0.025), spread.top1_hi = at(t1, 0.975);
  spread.top3_lo = at(t3, 0.025), spread.top3_hi = at(t3, 0.975);
}

namespace {
// The stretch of frames [a, b] the searcher cannot perform, or nullopt.
std::optional<std::pair<std::size_t, std::size_t>> impossible_stretch(const std::vector<BodyFrame>& frames) {
  using J = BodyJoint;
  if (frames.size() < 4) return std::nullopt;
  std::vector<float> low(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) low[i] = std::min(frames[i][J::left_foot].y, frames[i][J::right_foot].y);
  std::vector<float> sorted = low;
  std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 10), sorted.end());
  const float ground = sorted[sorted.size() / 10];
  std::optional<std::size_t> a, b;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    float hips = 0.5f * (f[J::left_hip].y + f[J::right_hip].y);
    bool airborne = low[i] > ground + 0.10f, inverted = f[J::head].y < hips;
    if (airborne || inverted) {
      if (!a) a = i;
      b = i;
    }
  }
  if (!a) return std::nullopt;
  return std::make_pair(*a, *b);
}
}  // namespace

engine::core::Result<StandInReport> evaluate_stand_in(const std::vector<ClipSource>& sources, const IndexSettings& settings,
                                                      std::uint64_t seed) {
  auto index = index_build(sources, settings);
  if (!index) return engine::core::unexpected(index.error());
  StandInReport report;
  const char* names[3] = {"unweighted (no time confidence)", "weighted, forest only (database unweighted)",
                          "weighted, re-ranked (database weighted the same way)"};
  std::array<StandInScore, 3> sc;
  for (int m = 0; m < 3; ++m) sc[std::size_t(m)].method = names[m];
  const double T = settings.window_s;
  for (std::size_t ci = 0; ci < sources.size(); ++ci) {
    const auto& src = sources[ci];
    auto clip = engine::anim::clip_resample(src.clip, settings.fps);
    auto mapping = engine::anim::body_map_auto(clip.skeleton);
    if (!mapping) continue;
    auto truth = engine::anim::clip_to_body_stream(clip, *mapping);
    auto stretch = impossible_stretch(truth.frames);
    if (!stretch) continue;
    double ta = truth.frames[stretch->first].time_s, tb = truth.frames[stretch->second].time_s;
    double window = std::min(T, truth.duration_s());
    if (tb - ta < 0.2 || tb - ta > 0.7 * window) continue;
    engine::anim::KinectSimOptions ko;
    ko.seed = stand_in_seed(seed, ci);
    ko.fps = settings.fps;
    auto sensed = engine::anim::kinect_simulate(clip, *mapping, ko);
    // the stand-in: the pose at the stretch's start, held through it
    std::optional<BodyFrame> held;
    for (auto& f : sensed.frames) {
      if (f.time_s < ta || f.time_s > tb) continue;
      if (!held) held = f;
      double t = f.time_s;
      f = *held;
      f.time_s = t;
    }
    double start = std::clamp(0.5 * (ta + tb) - 0.5 * T, 0.0, std::max(0.0, truth.duration_s() - T));
    QueryOptions plain;
    plain.top = 3;
    QueryOptions weighted = plain;
    weighted.time_confidence.push_back({ta - start - 0.05, tb - start + 0.05, 0.0f});
    QueryOptions forest_only = weighted;
    forest_only.rerank_time_weighted = false;
    const std::array<const QueryOptions*, 3> opts = {&plain, &forest_only, &weighted};
    bool any = false;
    for (std::size_t m = 0; m < 3; ++m) {
      auto r = index_query(*index, sensed.frames, start, *opts[m]);
      if (!r) continue;
      any = true;
      const std::size_t by_class =
          first_hit(r->ranking, 3, [&](const QueryResultEntry& e) { return index->clips[e.clip].label == src.label; });
      const std::size_t by_clip = first_hit(r->ranking, 3, [&](const QueryResultEntry& e) { return e.clip == ci; });
      sc[m].class_top1 += by_class == 0, sc[m].class_top3 += by_class < 3;
      sc[m].clip_top1 += by_clip == 0, sc[m].clip_top3 += by_clip < 3;
    }
    if (any) {
      ++report.queries;
      report.clips.push_back(index->clips[ci].name + " (" + src.label + ")");
    }
  }
  if (report.queries == 0)
    return fail(ErrorCode::invalid_argument, "stand-in protocol: no clip has an airborne or inverted stretch");
  for (auto& s : sc) {
    const double n = double(report.queries);
    s.class_top1 /= n, s.class_top3 /= n, s.clip_top1 /= n, s.clip_top3 /= n;
    report.methods.push_back(s);
  }
  return report;
}

std::string StandInReport::table() const {
  std::string out = fmt::format("{} stand-in queries (clips: ", queries);
  for (std::size_t i = 0; i < clips.size(); ++i) out += (i ? ", " : "") + clips[i];
  out += ")\n\n| query | class top-1 | class top-3 | clip top-1 | clip top-3 |\n|---|---|---|---|---|\n";
  for (const auto& m : methods)
    out += fmt::format("| {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} |\n", m.method, m.class_top1, m.class_top3, m.clip_top1, m.clip_top3);
  return out;
}

std::string RealEvalReport::table() const {
  std::string out = fmt::format(
      "Real Kinect windows, split `{}`: {} windows whose action is in the database ({} others are not; {} left out: "
      "no skeleton recorded), {} database labels; {} from a sensor tilted {:g} degrees or more "
      "(levelled by the shipped row; the paper's and the steps after it use the frames as recorded).\n\n",
      split, windows, outside_database, skipped_files, labels, tilted, SensorLevelOptions{}.min_tilt_deg);
  std::vector<std::string> dnames;
  if (!rows.empty())
    for (const auto& d : rows.front().datasets) dnames.push_back(d.name);
  out += "| configuration | top-1 | top-3 | macro top-1 |";
  for (const auto& d : dnames) out += fmt::format(" {} top-1 | {} top-3 |", d, d);
  out += " refused |\n|---|---|---|---|";
  for (std::size_t i = 0; i < dnames.size(); ++i) out += "---|---|";
  out += "---|\n";
  out += fmt::format("| chance (uniform over {} labels) | {:.3f} | {:.3f} | | ", labels, chance_top1, chance_top3);
  for (std::size_t i = 0; i < dnames.size(); ++i) out += " | |";
  out += " |\n";
  out += fmt::format("| frequency (the most common labels) | {:.3f} | {:.3f} | |", frequency_top1, frequency_top3);
  for (std::size_t i = 0; i < dnames.size(); ++i) out += " | |";
  out += " |\n";
  for (const auto& r : rows) {
    out += fmt::format("| {} | {:.3f} | {:.3f} | {:.3f} |", r.config, r.all.top1, r.all.top3, r.macro_top1);
    for (const auto& d : r.datasets) out += fmt::format(" {:.3f} | {:.3f} |", d.top1, d.top3);
    out += fmt::format(" {} |\n", r.refused);
  }
  if (!rows.empty()) {
    const auto& last = rows.back();
    const RealSpread& sp = last.spread;
    out += fmt::format(
        "\nHow far `{}` can be trusted: over the {} forest seeds top-1 {:.3f}-{:.3f}, top-3 {:.3f}-{:.3f}; 95% interval over the "
        "people (a bootstrap of the split's {} subjects, whole subjects resampled within each dataset, {} draws): top-1 {:.3f}-{:.3f}, "
        "top-3 {:.3f}-{:.3f}.\n",
        last.config, seeds, sp.seed_top1_min, sp.seed_top1_max, sp.seed_top3_min, sp.seed_top3_max, sp.subjects, sp.draws, sp.top1_lo,
        sp.top1_hi, sp.top3_lo, sp.top3_hi);
    out += fmt::format("\nPer class, `{}`:\n", last.config);
    out += "\n| class | windows | top-1 | top-3 | most frequent first answers |\n|---|---|---|---|---|\n";
    for (const auto& c : last.classes) {
      std::vector<std::pair<std::size_t, std::string>> answers;
      if (auto it = last.confusion.find(c.name); it != last.confusion.end())
        for (const auto& [label, n] : it->second) answers.emplace_back(n, label);
      std::stable_sort(answers.begin(), answers.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      std::string top;
      for (std::size_t k = 0; k < answers.size() && k < 3; ++k)
        top += fmt::format("{}{} {}", k ? ", " : "", answers[k].second, answers[k].first);
      out += fmt::format("| {} | {} | {:.3f} | {:.3f} | {} |\n", c.name, c.n, c.top1, c.top3, top);
    }
  }
  return out;
}

}  // namespace motion_search
