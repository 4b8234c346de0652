// fit_sensor_models: fits one SensorModel per real Kinect dataset in ../shared/data and writes
// them as assets/sensors/<dataset>.sensor (deterministic: the same data gives the same bytes).
// Only unlabelled statistics are read: positions, confidence and frame times; no labels.csv.
// The mocap reference is every CMU BVH clip of cmu_bvh_mb, mapped with body_map_auto.
//
//   fit_sensor_models --data ../shared/data --out assets/sensors
//
// MSR Action3D is read here rather than through assets::msr3d_load: the fit measures the sensor's
// own confidences, 0 for the joints it inferred (its neck, spine and feet almost always), while
// the loader gives those 0.5 since 2026-12-22 (what NiTE gives an inferred joint). So the simulated
// MSR copies' inferred joints sit near 0, below the forest's missing threshold; copies at the
// loader's 0.5 measured level on the real-sensor validation split (0.547 against 0.550 top-1,
// docs/RETRIEVAL.md), so the fit was left as it is.

#include <engine/anim/body_map.hpp>
#include <engine/anim/sensor_model.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/assets/kinect_datasets.hpp>
#include <engine/core/cli_checks.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/main_guard.hpp>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using engine::anim::BodyFrame;
using engine::anim::BodyStream;
using engine::core::Result;

[[noreturn]] void die(const std::string& message) {
  std::fprintf(stderr, "fit_sensor_models: error: %s\n", message.c_str());
  std::exit(1);
}

std::vector<fs::path> files_with_ext(const fs::path& dir, const std::string& ext) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) die(fmt::format("{}: {}", dir.string(), fs::exists(dir, ec) ? "not a folder" : "no such folder"));
  for (auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ext) continue;
    // a recording that cannot be read is an error, not a stream left out of the fit unnoticed
    if (!e.is_regular_file(ec)) die(fmt::format("{}: not a regular file", e.path().string()));
    out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) die(fmt::format("{}: no {} files", dir.string(), ext));
  return out;
}

// MSR Action3D 0-based joint index for each NiTE joint (same table as assets::msr3d_load).
constexpr std::array<int, engine::anim::kBodyJoints> kFromMsr = {19, 2, 0, 1, 7, 8, 11, 12, 3, 4, 5, 13, 14, 15, 16};

// Raw MSR file: 20 lines of `x y z confidence` per frame, 15 fps. A joint at exactly (0,0,0) is
// missing; any other keeps its position with its own confidence (0 included). Nullopt for an
// all-zero file (a13_s09_e02: no skeleton recorded).
std::optional<BodyStream> msr_raw(const fs::path& path) {
  auto text = engine::core::read_file(path);
  if (!text) die(text.error().message);
  std::istringstream in(*text);
  std::vector<std::array<double, 4>> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream ls(line);
    std::array<double, 4> r{};
    if (!(ls >> r[0] >> r[1] >> r[2] >> r[3]) || !std::isfinite(r[3]) || r[3] < 0.0 || r[3] > 1.0)
      die(fmt::format("{}:{}: expected x y z confidence", path.string(), line_no));
    rows.push_back(r);
  }
  if (rows.empty() || rows.size() % 20 != 0)
    die(fmt::format("{}: {} joint lines is not a whole number of 20-joint frames", path.string(), rows.size()));
  bool any = false;
  for (const auto& r : rows) any = any || r[0] != 0.0 || r[1] != 0.0 || r[2] != 0.0;
  if (!any) return std::nullopt;
  BodyStream s;
  s.set_meta("source", "msr_action3d");
  for (std::size_t f = 0; f < rows.size() / 20; ++f) {
    engine::anim::BodyFrame bf;
    bf.time_s = double(f) / 15.0;
    for (std::size_t j = 0; j < engine::anim::kBodyJoints; ++j) {
      const auto& r = rows[f * 20 + std::size_t(kFromMsr[j])];
      bool ok = std::isfinite(r[0]) && std::isfinite(r[1]) && std::isfinite(r[2]) &&
                !(r[0] == 0.0 && r[1] == 0.0 && r[2] == 0.0);
      bf.positions[j] = ok ? glm::vec3(float(r[0]), float(r[1]), float(r[2])) : glm::vec3(NAN);
      bf.confidence[j] = ok ? float(r[3]) : 0.0f;
    }
    s.frames.push_back(bf);
  }
  return s;
}

template <typename Load>
std::vector<BodyStream> load_all(const std::vector<fs::path>& files, Load load) {
  std::vector<BodyStream> out;
  for (const auto& f : files) {
    auto s = load(f);
    if (!s) die(s.error().message);
    // a recording without one joint position in it (every value NaN: MSRC-12's P1_1_12A_p19 is
    // empty from start to end) is the sensor losing the body for all of it: fitted as such, and said
    const bool any = std::any_of(s->frames.begin(), s->frames.end(), [](const BodyFrame& b) {
      for (std::size_t j = 0; j < engine::anim::kBodyJoints; ++j)
        if (b.confidence[j] > 0.0f && std::isfinite(b.positions[j].x) && std::isfinite(b.positions[j].y) && std::isfinite(b.positions[j].z))
          return true;
      return false;
    });
    if (!any)
      std::fprintf(stderr, "fit_sensor_models: note: %s: no joint tracked in any of its %zu frames (fitted as a whole-body loss)\n",
                   f.string().c_str(), s->frames.size());
    out.push_back(std::move(*s));
  }
  return out;
}

int run(int argc, char** argv) {
  CLI::App app{"fits utkinect.sensor, msr3d.sensor and msrc12.sensor from the real recordings in --data\n"
               "(utkinect_action3d, msr_action3d, msrc12_kinect_gestures; mocap reference cmu_bvh_mb)",
               "fit_sensor_models"};
  std::string data_arg, out_arg;
  app.add_option("--data", data_arg, "the real-data folder, e.g. ../shared/data")->required();
  app.add_option("--out", out_arg, "the folder to write the .sensor files to, e.g. assets/sensors")->required();
  if (auto rc = engine::core::cli_parse(app, "fit_sensor_models", argc, argv)) return *rc;
  const fs::path data = data_arg, out = out_arg;
  std::error_code ec;
  if (!fs::is_directory(data, ec)) die(fmt::format("{}: {}", data.string(), fs::exists(data, ec) ? "not a folder" : "no such folder"));
  fs::create_directories(out, ec);
  if (ec) die(fmt::format("{}: cannot create: {}", out.string(), ec.message()));

  // mocap reference
  std::vector<BodyStream> mocap;
  for (const auto& f : files_with_ext(data / "cmu_bvh_mb", ".bvh")) {
    auto clip = engine::assets::bvh_load(f);
    if (!clip) die(clip.error().message);
    auto mapping = engine::anim::body_map_auto(clip->skeleton);
    if (!mapping) die(mapping.error().message);
    mocap.push_back(engine::anim::clip_to_body_stream(*clip, *mapping));
  }

  struct Dataset {
    const char* name;
    std::vector<BodyStream> streams;
    std::string what;
  };
  std::vector<Dataset> sets;
  sets.push_back({"utkinect", load_all(files_with_ext(data / "utkinect_action3d" / "joints", ".txt"),
                                       [](const fs::path& p) { return engine::assets::utkinect_load(p); }),
                  "UTKinect-Action3D (Kinect v1, Kinect SDK; only tracked frames stored)"});
  {
    std::vector<BodyStream> msr;
    for (const auto& f : files_with_ext(data / "msr_action3d" / "skeleton3D", ".txt"))
      if (auto s = msr_raw(f)) msr.push_back(std::move(*s));
    sets.push_back({"msr3d", std::move(msr), "MSR Action3D (depth-camera skeletons, continuous confidence, 15 fps)"});
  }
  sets.push_back({"msrc12", load_all(files_with_ext(data / "msrc12_kinect_gestures" / "data", ".csv"),
                                     [](const fs::path& p) { return engine::assets::msrc12_load(p); }),
                  "MSRC-12 (Kinect v1, Kinect SDK, 30 Hz)"});

  for (const auto& d : sets) {
    engine::anim::SensorFitOptions o;
    o.name = d.name;
    auto m = engine::anim::sensor_model_fit(d.streams, mocap, o);
    if (!m) die(fmt::format("{}: {}", d.name, m.error().message));
    std::string text = engine::anim::sensor_model_to_text(*m);
    // comments after the version line: provenance and the command that regenerates the file
    auto nl = text.find('\n') + 1;
    text.insert(nl, fmt::format("# {}: fitted from {} streams of {}\n"
                                "# against {} CMU mocap clips (cmu_bvh_mb); generated, do not edit. Regenerate with\n"
                                "#   build/bin/fit_sensor_models --data ../shared/data --out assets/sensors\n",
                                d.name, d.streams.size(), d.what, mocap.size()));
    auto path = out / (std::string(d.name) + ".sensor");
    if (auto st = engine::core::write_file_atomic(path, text); !st) die(st.error().message);
    std::printf("wrote %s (%zu streams)\n", path.string().c_str(), d.streams.size());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return engine::core::guarded_main("fit_sensor_models", [&] { return run(argc, argv); });
}
