// BVH import speed in MB/s: the embedded library (always there) and, when present, the CMU
// MotionBuilder files in ../shared/data. Parsing includes Euler -> quaternion conversion, unit
// detection and the leading-frame check; the file read is excluded (text is in memory).

#include <engine/assets/bvh.hpp>
#include <engine/core/fs.hpp>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

namespace {

std::vector<std::pair<std::string, std::string>> load_dir(const std::filesystem::path& dir) {
  std::vector<std::pair<std::string, std::string>> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  for (auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".bvh")
      if (auto t = engine::core::read_file(e.path())) out.emplace_back(e.path().string(), std::move(*t));
  return out;
}

void run(benchmark::State& state, const std::vector<std::pair<std::string, std::string>>& files) {
  if (files.empty()) {
    state.SkipWithError("no BVH files found");
    return;
  }
  std::size_t bytes = 0;
  for (const auto& f : files) bytes += f.second.size();
  for (auto _ : state) {
    for (const auto& [name, text] : files) {
      auto clip = engine::assets::bvh_parse(text, name);
      benchmark::DoNotOptimize(clip);
    }
  }
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(bytes));
  state.counters["files"] = double(files.size());
}

void BM_BvhParseEmbedded(benchmark::State& state) {
  static auto files = load_dir(engine::core::assets_dir() / "motion" / "clips");
  run(state, files);
}
BENCHMARK(BM_BvhParseEmbedded)->Unit(benchmark::kMillisecond);

void BM_BvhParseCmuMb(benchmark::State& state) {
  auto data = engine::core::shared_data_dir();
  static auto files = data.empty() ? decltype(load_dir("")){} : load_dir(data / "cmu_bvh_mb");
  run(state, files);
}
BENCHMARK(BM_BvhParseCmuMb)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
