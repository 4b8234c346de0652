// bench_motion_search: timed measurements of the retrieval core (figures in docs/BENCHMARKS.md).
//   bench_motion_search latency [DIR...]     query latency median/p99 at 64 and 256 trees, one thread
//   bench_motion_search warm [DIR...]        warm query latency, 64 trees, one thread: each window queried
//                                            10 times in a row, the first left out; features, forest, total
//   bench_motion_search cold MOSEARCH INDEX STREAM [N]
//                                            a whole `MOSEARCH query --index INDEX STREAM --json` process
//                                            (exec'd with an argument vector, no shell) N times (default
//                                            30): load index + one query, median/p90/min wall time
//   bench_motion_search build [DIR...]       index build time with 1 and 2 threads
//   bench_motion_search scaling [DIR...]     build time and memory as the database grows 1x, 4x, 16x
//   bench_motion_search peer FEATURES.csv HOLDOUT_SUBJECT TREES MTRY
//                                            our forest on an exported feature matrix, the protocol
//                                            of bench/peers/*.py|R (label classes; train = other subjects,
//                                            test = held-out subject's simulated-sensor windows)
// DIR defaults to the real mocap folders of ../shared/data (CMU, Bandai, DeepMimic), else assets/motion.

#include <motion_search/motion_index.hpp>

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/assets/labels.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/time.hpp>

#include <fmt/core.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>

using namespace motion_search;

extern char** environ;

namespace {

std::vector<std::filesystem::path> default_inputs() {
  auto d = engine::core::shared_data_dir();
  std::vector<std::filesystem::path> out;
  if (!d.empty())
    for (const char* sub : {"cmu_bvh_mb", "cmu_bvh_daz", "cmu_bvh_asfnames", "bandai_namco_motion", "deepmimic_motions/motions",
                            "cmu_bvh_more"})
      if (std::filesystem::exists(d / sub)) out.push_back(d / sub);
  if (out.empty()) out.push_back(engine::core::assets_dir() / "motion" / "clips");
  return out;
}

std::vector<ClipSource> sources(int argc, char** argv) {
  std::vector<std::filesystem::path> in;
  for (int i = 2; i < argc; ++i) in.push_back(argv[i]);
  if (in.empty()) in = default_inputs();
  auto s = load_clip_sources(in, {});
  if (!s) {
    std::fprintf(stderr, "bench_motion_search: error: %s\n", s.error().message.c_str());
    std::exit(1);
  }
  double total = 0;
  for (const auto& c : *s) total += c.clip.duration_s();
  std::printf("database: %zu clips, %.0f s of motion\n", s->size(), total);
  return std::move(*s);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(p * double(v.size())))];
}

// Simulated Kinect streams of every third clip, the query streams of the latency modes.
std::vector<engine::anim::BodyStream> query_streams(const std::vector<ClipSource>& src) {
  std::vector<engine::anim::BodyStream> streams;
  for (std::size_t i = 0; i < src.size(); i += 3) {
    auto clip = engine::anim::clip_resample(src[i].clip, 30.0);
    engine::anim::KinectSimOptions o;
    o.seed = i;
    streams.push_back(engine::anim::kinect_simulate(clip, engine::anim::body_map_auto(clip.skeleton).value(), o));
  }
  return streams;
}

int latency(int argc, char** argv) {
  auto src = sources(argc, argv);
  // queries: simulated Kinect streams of the clips themselves, random windows
  auto streams = query_streams(src);
  std::printf("| trees | median us (features + forest) | p99 us | median us (features only) | median us (forest only) | p99 us |\n|---|---|---|---|---|---|\n");
  for (int trees : {64, 256}) {
    IndexSettings st;
    st.forest.trees = trees;
    auto index = index_build(src, st).value();
    std::mt19937 rng(1);
    std::vector<double> full, forest_only, features_only;
    for (int k = 0; k < 3000; ++k) {
      const auto& s = streams[std::size_t(k) % streams.size()];
      double start = std::uniform_real_distribution<double>(0, std::max(0.0, s.duration_s() - st.window_s))(rng);
      auto r = index_query(index, s.frames, start, {});
      if (!r) continue;
      full.push_back(r->elapsed_us);
      auto tf = std::chrono::steady_clock::now();
      auto q = query_features(index, s.frames, start, {}).value();
      features_only.push_back(seconds_since(tf) * 1e6);
      auto t0 = std::chrono::steady_clock::now();
      auto rr = index_rank(index, q, {});
      forest_only.push_back(seconds_since(t0) * 1e6);
      (void)rr;
    }
    std::printf("| %d | %.1f | %.1f | %.1f | %.1f | %.1f |\n", trees, percentile(full, 0.5), percentile(full, 0.99),
                percentile(features_only, 0.5), percentile(forest_only, 0.5), percentile(forest_only, 0.99));
  }
  return 0;
}

// Warm: the same process, the same window repeated back to back (caches hold the window's tree
// paths), 64 trees, one thread. Features = query_features, forest = index_rank (votes, label sums,
// offsets, the ranked list), total = both.
int warm(int argc, char** argv) {
  auto src = sources(argc, argv);
  auto streams = query_streams(src);
  IndexSettings st;
  st.forest.trees = 64;
  st.forest.threads = 1;
  auto index = index_build(src, st).value();
  std::vector<BodyScale> scales;
  std::vector<std::optional<SensorLevel>> levels;  // the module keeps the sensor's vertical per performer too
  for (const auto& s : streams) scales.push_back(body_scale_estimate(s.frames).value()), levels.push_back(sensor_level_estimate(s.frames));
  std::printf("%zu query windows, each queried %d times in a row (the first left out), 64 trees, one thread\n", std::size_t(300), 10);
  std::printf("| body scale | part | median us | p99 us |\n|---|---|---|---|\n");
  // with the window's own size estimate (mosearch query), and with the performer's size known
  // beforehand (the engine module's running per-performer estimate, QueryOptions::body_scale, and
  // its sensor's vertical, QueryOptions::sensor_level)
  for (bool known_scale : {false, true}) {
    std::mt19937 rng(1);
    std::vector<double> features, forest, total;
    const int repeats = 10;
    for (int k = 0; k < 300; ++k) {
      const std::size_t si = std::size_t(k) % streams.size();
      const auto& s = streams[si];
      QueryOptions qo;
      qo.sensor_level = levels[si] ? &*levels[si] : nullptr;  // mosearch query measures it over the file, the module over the performer
      if (known_scale) qo.body_scale = &scales[si];
      double start = std::uniform_real_distribution<double>(0, std::max(0.0, s.duration_s() - st.window_s))(rng);
      for (int rep = 0; rep < repeats; ++rep) {
        auto t0 = std::chrono::steady_clock::now();
        auto q = query_features(index, s.frames, start, qo);
        auto t1 = std::chrono::steady_clock::now();
        if (!q) break;
        auto r = index_rank(index, *q, qo);
        auto t2 = std::chrono::steady_clock::now();
        if (r.ranking.empty()) std::abort();
        if (rep == 0) continue;  // the first of each window pays its cache misses
        features.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        forest.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
        total.push_back(std::chrono::duration<double, std::micro>(t2 - t0).count());
      }
    }
    const char* how = known_scale ? "performer's (module)" : "window's own (CLI)";
    std::printf("| %s | features (query_features) | %.1f | %.1f |\n", how, percentile(features, 0.5), percentile(features, 0.99));
    std::printf("| %s | forest (index_rank) | %.1f | %.1f |\n", how, percentile(forest, 0.5), percentile(forest, 0.99));
    std::printf("| %s | total | %.1f | %.1f |\n", how, percentile(total, 0.5), percentile(total, 0.99));
  }
  return 0;
}

// Cold: one whole mosearch process per run (exec, load the index, read the stream, one query,
// print), timed from spawn to exit.
int cold(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: bench_motion_search cold MOSEARCH INDEX STREAM [N]\n");
    return 2;
  }
  const int n = argc > 5 ? std::max(1, std::atoi(argv[5])) : 30;
  std::vector<std::string> args{argv[2], "query", "--index", argv[3], argv[4], "--json"};
  std::vector<char*> av;
  for (auto& a : args) av.push_back(a.data());
  av.push_back(nullptr);
  std::vector<double> wall;
  for (int i = 0; i < n; ++i) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    auto t0 = std::chrono::steady_clock::now();
    int err = posix_spawn(&pid, av[0], &fa, nullptr, av.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (err != 0) {
      std::fprintf(stderr, "bench_motion_search: error: cannot run %s: %s\n", av[0], std::strerror(err));
      return 1;
    }
    int status = 0;
    waitpid(pid, &status, 0);
    wall.push_back(seconds_since(t0) * 1e3);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::fprintf(stderr, "bench_motion_search: error: %s query exited with status %d\n", av[0], status);
      return 1;
    }
  }
  std::printf("cold process (%s query --index %s %s --json), %d runs: median %.2f ms, p90 %.2f ms, min %.2f ms\n", av[0], av[3],
              av[4], n, percentile(wall, 0.5), percentile(wall, 0.9), *std::min_element(wall.begin(), wall.end()));
  return 0;
}

int build(int argc, char** argv) {
  auto src = sources(argc, argv);
  std::printf("| threads | build s (64 trees) | windows | samples |\n|---|---|---|---|\n");
  for (int threads : {1, 2}) {
    IndexSettings st;
    st.forest.threads = threads;
    auto t0 = std::chrono::steady_clock::now();
    auto index = index_build(src, st).value();
    std::printf("| %d | %.2f | %zu | %zu |\n", threads, seconds_since(t0), index.windows.size(), index.samples.rows());
  }
  return 0;
}

long max_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

int scaling(int argc, char** argv) {
  auto src = sources(argc, argv);
  std::printf("| scale | clips | samples | build s | index MB | peak RSS MB |\n|---|---|---|---|---|---|\n");
  std::mt19937 rng(3);
  std::normal_distribution<float> jitter(0.0f, 0.02f);
  for (int scale : {1, 4, 16}) {
    std::vector<ClipSource> db;
    for (int copy = 0; copy < scale; ++copy)
      for (const auto& s : src) {
        ClipSource c = s;
        if (copy > 0) {  // replicated with jitter: every local rotation perturbed by ~1 degree
          c.clip.name += fmt::format("~{}", copy);
          for (auto& q : c.clip.local_rotations.storage())
            q = glm::normalize(q * glm::quat(1.0f, jitter(rng), jitter(rng), jitter(rng)));
        }
        db.push_back(std::move(c));
      }
    IndexSettings st;
    auto t0 = std::chrono::steady_clock::now();
    auto index = index_build(std::move(db), st).value();
    double secs = seconds_since(t0);
    std::printf("| %dx | %zu | %zu | %.2f | %.1f | %.0f |\n", scale, index.clips.size(), index.samples.rows(), secs,
                double(index_serialize(index).size()) / 1e6, double(max_rss_kb()) / 1024.0);
  }
  return 0;
}

int peer(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: bench_motion_search peer FEATURES.csv HOLDOUT_SUBJECT TREES MTRY\n");
    return 2;
  }
  auto rows = engine::assets::csv_parse(engine::core::read_file(argv[2]).value(), argv[2]).value();
  const std::string holdout = argv[3];
  const int trees = std::atoi(argv[4]), mtry = std::atoi(argv[5]);
  const auto& header = rows[0];
  std::size_t first_feature = 6;
  std::map<std::string, std::uint32_t> label_id;
  std::vector<float> xtr, xte;
  std::vector<std::uint32_t> ytr, yte;
  const std::size_t nf = header.size() - first_feature;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto& row = rows[r];
    auto [it, _] = label_id.emplace(row[2], std::uint32_t(label_id.size()));
    bool test = row[3] == holdout;
    if (test && row[5] != "2") continue;  // test on the held-out subject's sensor-degraded windows
    auto& x = test ? xte : xtr;
    for (std::size_t f = 0; f < nf; ++f) x.push_back(std::strtof(row[first_feature + f].c_str(), nullptr));
    (test ? yte : ytr).push_back(it->second);
  }
  ForestParams p;
  p.trees = trees;
  p.candidates = mtry;
  p.balance_classes = false;
  auto t0 = std::chrono::steady_clock::now();
  auto f = forest_train(engine::core::Span2D<const float>(xtr.data(), ytr.size(), nf), ytr, std::uint32_t(label_id.size()), p);
  double train_s = seconds_since(t0);
  std::vector<float> ones(nf, 1.0f);
  std::vector<double> lat;
  int correct = 0;
  VoteOptions o;
  o.weighted = false;
  for (std::size_t i = 0; i < yte.size(); ++i) {
    std::vector<double> s(label_id.size(), 0.0);
    auto t1 = std::chrono::steady_clock::now();
    forest_vote(s, nullptr, f, std::span<const float>(xte.data() + i * nf, nf), ones, o);
    auto best = std::uint32_t(std::max_element(s.begin(), s.end()) - s.begin());
    lat.push_back(seconds_since(t1) * 1e6);
    correct += best == yte[i];
  }
  std::sort(lat.begin(), lat.end());
  std::printf("ours: train %.3f s, predict median %.1f us, accuracy %.3f (%zu train, %zu test, %zu features)\n", train_s,
              lat[lat.size() / 2], double(correct) / double(yte.size()), ytr.size(), yte.size(), nf);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string mode = argc > 1 ? argv[1] : "latency";
  if (mode == "latency") return latency(argc, argv);
  if (mode == "warm") return warm(argc, argv);
  if (mode == "cold") return cold(argc, argv);
  if (mode == "build") return build(argc, argv);
  if (mode == "scaling") return scaling(argc, argv);
  if (mode == "peer") return peer(argc, argv);
  std::fprintf(stderr, "usage: bench_motion_search latency|warm|build|scaling [DIR...] | cold MOSEARCH INDEX STREAM [N] | peer FEATURES.csv SUBJECT TREES MTRY\n");
  return 2;
}
