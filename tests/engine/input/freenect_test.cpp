// libfreenect: the disparity model, the fakenect recording writer, and replays through the real
// FreenectSource under Debian's fakenect library (ctest puts its folder first on LD_LIBRARY_PATH,
// as Debian's `fakenect` wrapper does; each replay runs in a process of its own, because fakenect
// reads one index per process). Without a Kinect, the real library must say so in one message.

#include <engine/input/freenect_source.hpp>

#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>
#include <engine/input/body_input.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <thread>

using namespace engine;

namespace {

// The quantisation a Kinect's 11-bit disparity forces, from its geometry alone: depth
// z = b f / (d0 - d) makes one raw step (a quarter disparity pixel, of size p at the reference
// plane R, baseline E) worth dz = z^2 p / (4 * 10 R E) mm. Nearest-step encoding is off by half
// of that, and libfreenect truncates its table to whole millimetres (one more).
double quantisation_tolerance_mm(double z_mm) {
  const double p = 0.1042, R = 120.0, E = 7.5;  // the reference zero-plane parameters
  const double step = z_mm * z_mm * p / (4.0 * 10.0 * R * E);
  return 0.5 * step * 1.05 + 1.0;
}

constexpr int kW = 640, kH = 480;
constexpr int kFrames = 20;
constexpr double kSphereRadiusM = 0.25, kSphereZM = 2.2;

glm::vec3 sphere_centre(int k) { return {-0.6f + 0.06f * float(k), 0.05f, float(kSphereZM)}; }

// A scene with known depth: a wall at 3 m, a box face at 1.5 m, a band with no reading (the
// Kinect's shadow at the image edge), and a sphere moving left to right at 2.2 m, ray-traced
// per pixel with the Kinect v1 intrinsics.
bodytrack::DepthFrame scene_frame(int k) {
  bodytrack::DepthFrame f;
  f.time_s = double(k) / 30.0;
  f.intrinsics = bodytrack::DepthIntrinsics::kinect_v1(kW, kH);
  f.mm.assign(std::size_t(kW) * kH, 3000);
  const glm::vec3 c = sphere_centre(k);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      std::uint16_t& px = f.mm[std::size_t(v) * kW + std::size_t(u)];
      if (u >= 600) {
        px = 0;
        continue;
      }
      if (u >= 60 && u < 160 && v >= 300 && v < 420) px = 1500;
      const glm::vec3 d = bodytrack::depth_to_camera(f.intrinsics, float(u), float(v), 1000.0f);  // the ray at z = 1 m
      const double a = glm::dot(d, d), b = -2.0 * glm::dot(d, c), cc = glm::dot(c, c) - kSphereRadiusM * kSphereRadiusM;
      const double disc = b * b - 4 * a * cc;
      if (disc >= 0) px = std::uint16_t(std::lround(1000.0 * (-b - std::sqrt(disc)) / (2 * a)));
    }
  return f;
}

// The sphere's silhouette (depths between the box and the wall) as a pixel centroid.
glm::vec2 sphere_centroid(const bodytrack::DepthFrame& f, double* mean_mm = nullptr) {
  double su = 0, sv = 0, sz = 0, n = 0;
  for (int v = 0; v < f.height(); ++v)
    for (int u = 0; u < f.width(); ++u)
      if (const auto z = f.at(u, v); z > 1800 && z < 2600) su += u, sv += v, sz += z, n += 1;
  if (mean_mm) *mean_mm = n > 0 ? sz / n : 0.0;
  return n > 0 ? glm::vec2(float(su / n), float(sv / n)) : glm::vec2(-1.0f);
}

std::vector<bodytrack::DepthFrame> scene_frames() {
  std::vector<bodytrack::DepthFrame> frames;
  for (int k = 0; k < kFrames; ++k) frames.push_back(scene_frame(k));
  return frames;
}

bool fakenect_present() { return !input::fakenect_library_dir().empty(); }
#define REQUIRE_FAKENECT()                                                                                           \
  if (!fakenect_present())                                                                                           \
  GTEST_SKIP() << "fakenect's replay library (Debian libfreenect0.5, " ENGINE_FAKENECT_HINT ") is not installed"
#define ENGINE_FAKENECT_HINT "/usr/lib/x86_64-linux-gnu/fakenect/libfreenect.so.0.5"

// Opens the replay of `folder` under fakenect (the test's LD_LIBRARY_PATH) and collects every frame.
std::unique_ptr<input::FreenectSource> open_replay(const std::filesystem::path& folder) {
  ::setenv("FAKENECT_PATH", folder.c_str(), 1);
  input::FreenectOptions options;
  options.max_queued = 64;  // nothing dropped on a loaded machine: the test checks every frame
  auto src = input::FreenectSource::open(options);
  EXPECT_TRUE(src) << src.error().message;
  if (!src) return nullptr;
  EXPECT_TRUE((*src)->replay()) << "the real libfreenect was loaded: LD_LIBRARY_PATH must start with fakenect's folder ("
                                << input::fakenect_library_dir() << ")";
  return std::move(*src);
}

}  // namespace

TEST(KinectDepth, RawToMmFollowsTheMeasuredKinectCurve) {
  // an empirical fit of real Kinects (z = 0.1236 tan(raw / 2842.5 + 1.1863) m, OpenKinect wiki),
  // independent of libfreenect's geometric model: the two agree within a few percent in range
  const auto table = input::kinect_raw_to_mm_table();
  for (int raw = 450; raw <= 1000; raw += 25) {
    const double fit_mm = 1000.0 * 0.1236 * std::tan(raw / 2842.5 + 1.1863);
    EXPECT_NEAR(table[std::size_t(raw)], fit_mm, 0.04 * fit_mm) << "raw " << raw;
  }
  EXPECT_EQ(table[input::kKinectRawNoValue], 0);  // no reading
  EXPECT_EQ(table[1500], 0);                      // past the model's infinity
  for (int raw = 1; raw < 1000; ++raw) EXPECT_LE(table[std::size_t(raw - 1)], table[std::size_t(raw)]) << raw;
}

TEST(KinectDepth, MmToRawIsTheNearestStep) {
  const auto table = input::kinect_raw_to_mm_table();
  double worst_share = 0.0;  // of the allowed error: the tolerance is not so loose that anything passes
  for (int mm = 500; mm <= 4500; ++mm) {
    const auto raw = input::kinect_mm_to_raw(table, std::uint16_t(mm));
    ASSERT_NE(raw, input::kKinectRawNoValue) << mm;
    const double err = std::abs(double(table[raw]) - mm);
    ASSERT_LE(err, quantisation_tolerance_mm(mm)) << mm << " mm -> raw " << raw << " -> " << table[raw];
    worst_share = std::max(worst_share, err / quantisation_tolerance_mm(mm));
  }
  EXPECT_GT(worst_share, 0.5);
  EXPECT_EQ(input::kinect_mm_to_raw(table, 0), input::kKinectRawNoValue);
  EXPECT_EQ(input::kinect_mm_to_raw(table, 100), input::kKinectRawNoValue);    // nearer than the sensor can say
  EXPECT_EQ(input::kinect_mm_to_raw(table, 12000), input::kKinectRawNoValue);  // farther than libfreenect's 10 m
}

TEST(FakenectWrite, WritesFakenectsIndexAndDepthFiles) {
  const auto dir = test::temp_dir() / "rec";
  auto frames = scene_frames();
  frames.resize(3);
  ASSERT_TRUE(input::fakenect_write(dir, frames));
  auto index = core::read_file(dir / "INDEX.txt");
  ASSERT_TRUE(index);
  std::vector<std::string> names;
  for (std::size_t at = 0; at < index->size();) {
    const auto end = index->find('\n', at);
    ASSERT_NE(end, std::string::npos) << "every index line ends with a newline";
    names.push_back(index->substr(at, end - at));
    at = end + 1;
  }
  ASSERT_EQ(names.size(), 3u);
  const auto table = input::kinect_raw_to_mm_table();
  for (std::size_t k = 0; k < names.size(); ++k) {
    char type = 0;
    double t = 0;
    unsigned stamp = 0;
    ASSERT_EQ(std::sscanf(names[k].c_str(), "%c-%lf-%u", &type, &t, &stamp), 3) << names[k];  // fakenect's own parse
    EXPECT_EQ(type, 'd');
    EXPECT_NEAR(t, 1.0 + double(k) / 30.0, 1e-6);
    auto bytes = core::read_file(dir / names[k]);
    ASSERT_TRUE(bytes) << bytes.error().message;
    const std::string header = "P5 640 480 65535\n";
    ASSERT_EQ(bytes->substr(0, header.size()), header);
    ASSERT_EQ(bytes->size(), header.size() + 640u * 480u * 2u);
    auto raw_at = [&](int u, int v) {
      std::uint16_t r = 0;
      std::memcpy(&r, bytes->data() + header.size() + 2 * (std::size_t(v) * 640 + std::size_t(u)), 2);
      return r;
    };
    EXPECT_EQ(raw_at(620, 10), input::kKinectRawNoValue);  // no reading
    EXPECT_NEAR(table[raw_at(100, 350)], 1500.0, quantisation_tolerance_mm(1500));  // the box face
    EXPECT_NEAR(table[raw_at(400, 20)], 3000.0, quantisation_tolerance_mm(3000));  // the wall
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "device.json"));
}

TEST(FakenectWrite, RefusesWhatFakenectCannotReplay) {
  const auto dir = test::temp_dir() / "rec";
  bodytrack::DepthFrame small;
  small.intrinsics = bodytrack::DepthIntrinsics::kinect_v1(320, 240);
  small.mm.assign(320 * 240, 1000);
  std::vector<bodytrack::DepthFrame> frames{small};
  auto r = input::fakenect_write(dir, frames);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("640x480"), std::string::npos) << r.error().message;
  auto backwards = scene_frames();
  backwards.resize(2);
  backwards[1].time_s = -1.0;
  r = input::fakenect_write(dir, backwards);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("frame 1"), std::string::npos) << r.error().message;
  EXPECT_FALSE(std::filesystem::exists(dir / "INDEX.txt"));
}

TEST(FreenectLibrary, MissingLibraryIsOneClearError) {
  input::FreenectOptions options;
  options.library = "/no/such/folder/libfreenect.so.0.5";
  auto r = input::FreenectSource::open(options);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("no Kinect found through libfreenect"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("libfreenect0.5"), std::string::npos) << r.error().message;  // what to install
}

TEST(FreenectDevice, NoKinectIsOneClearError) {
  // the real library (no fakenect on the path): this machine has no Kinect on USB
  ::unsetenv("FAKENECT_PATH");
  auto r = input::FreenectSource::open();
  if (r && !(*r)->replay()) GTEST_SKIP() << "a Kinect is attached: " << (*r)->describe();
  ASSERT_FALSE(r) << "fakenect was loaded: this test needs the real libfreenect";
  EXPECT_NE(r.error().message.find("no Kinect found through libfreenect"), std::string::npos) << r.error().message;
  EXPECT_EQ(r.error().message.find('\n'), std::string::npos) << "one line";
}

TEST(FakenectMissing, EmptyOrMissingRecordingIsOneClearError) {
  REQUIRE_FAKENECT();
  const auto dir = test::temp_dir();
  ::unsetenv("FAKENECT_PATH");
  auto r = input::FreenectSource::open();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("FAKENECT_PATH"), std::string::npos) << r.error().message;
  for (const auto& folder : {dir, dir / "missing"}) {
    ::setenv("FAKENECT_PATH", folder.c_str(), 1);
    r = input::FreenectSource::open();
    ASSERT_FALSE(r) << folder;
    EXPECT_NE(r.error().message.find("no Kinect found through libfreenect"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(folder.string()), std::string::npos) << r.error().message;
  }
}

TEST(FakenectMissing, DamagedRecordingIsRefusedBeforeFakenectReadsIt) {
  // fakenect exits the process on a missing frame file and over-reads a short one: both are
  // refused first, naming the index line or the file
  REQUIRE_FAKENECT();
  const auto dir = test::temp_dir() / "rec";
  auto frames = scene_frames();
  frames.resize(2);
  ASSERT_TRUE(input::fakenect_write(dir, frames));
  auto index = *core::read_file(dir / "INDEX.txt");
  const std::string first = index.substr(0, index.find('\n'));
  ::setenv("FAKENECT_PATH", dir.c_str(), 1);

  ASSERT_TRUE(core::write_file_atomic(dir / "INDEX.txt", index + "d-9.000000-7.pgm\n"));
  auto r = input::FreenectSource::open();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("INDEX.txt:3"), std::string::npos) << r.error().message;

  // fakenect sleeps as long as the times say: a time of inf or a gap of a day kept its replay
  // thread asleep, and the engine's exit waited on it (the second audit, 2026-12-18)
  for (const char* bad : {"d-inf-7.pgm", "d-nan-7.pgm", "d-86400.000000-7.pgm", "d-1e9-7.pgm"}) {
    ASSERT_TRUE(core::write_file_atomic(dir / "INDEX.txt", index + bad + "\n"));
    r = input::FreenectSource::open();
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().message.find("INDEX.txt:3: frame time"), std::string::npos) << r.error().message;
  }

  ASSERT_TRUE(core::write_file_atomic(dir / "INDEX.txt", index));
  ASSERT_TRUE(core::write_file_atomic(dir / first, "P5 640 480 65535\nshort"));
  r = input::FreenectSource::open();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find(first), std::string::npos) << r.error().message;
}

TEST(FakenectReplay, ReplaysTheWrittenDepthInMm) {
  REQUIRE_FAKENECT();
  const auto dir = test::temp_dir() / "rec";
  const auto frames = scene_frames();
  ASSERT_TRUE(input::fakenect_write(dir, frames));
  auto src = open_replay(dir);
  ASSERT_TRUE(src);
  ASSERT_TRUE(src->replay());
  std::vector<bodytrack::DepthFrame> got;
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::seconds(120);  // a hang guard, not a timing
  while (!src->finished() && std::chrono::steady_clock::now() < end) {
    const double now_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    auto r = src->poll(now_s, got);
    ASSERT_TRUE(r) << r.error().message;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(src->finished()) << "the recording did not end";
  EXPECT_TRUE(src->connected());
  EXPECT_EQ(src->frames_dropped(), 0u);
  ASSERT_EQ(got.size(), frames.size());
  const auto k1 = bodytrack::DepthIntrinsics::kinect_v1(640, 480);
  for (std::size_t k = 0; k < got.size(); ++k) {
    const auto& g = got[k];
    ASSERT_EQ(g.width(), 640);
    ASSERT_EQ(g.height(), 480);
    ASSERT_EQ(g.mm.size(), frames[k].mm.size());
    EXPECT_FLOAT_EQ(g.intrinsics.fx, k1.fx);
    if (k > 0) {
      EXPECT_GE(g.time_s, got[k - 1].time_s);
    }
    std::size_t bad = 0;
    for (std::size_t i = 0; i < g.mm.size(); ++i) {
      const double want = frames[k].mm[i];
      const bool ok = want == 0 ? g.mm[i] == 0 : std::abs(double(g.mm[i]) - want) <= quantisation_tolerance_mm(want);
      if (!ok && bad++ < 3)
        ADD_FAILURE() << "frame " << k << " pixel (" << i % 640 << ", " << i / 640 << "): wrote " << want << " mm, replayed " << g.mm[i];
    }
    EXPECT_EQ(bad, 0u) << "frame " << k;
    // the moving figure is where it was written, frame by frame (order kept, nothing skipped)
    const glm::vec2 want_c = sphere_centroid(frames[k]), got_c = sphere_centroid(g);
    EXPECT_NEAR(got_c.x, want_c.x, 0.5f) << k;
    EXPECT_NEAR(got_c.y, want_c.y, 0.5f) << k;
    const glm::vec2 projected = bodytrack::camera_to_depth(k1, sphere_centre(int(k)));
    EXPECT_NEAR(got_c.x, projected.x, 3.0f) << k;
  }
  std::vector<bodytrack::DepthFrame> after;
  auto r = src->poll(100.0, after);
  EXPECT_TRUE(r);
  EXPECT_TRUE(after.empty());
}

TEST(FakenectReplay, TrackedBodiesFollowTheMovingFigure) {
  // the replay through a TrackedBodySource: a stand-in tracker (the sphere's silhouette centroid,
  // unprojected) gives one body per depth frame, following the sphere's known path
  REQUIRE_FAKENECT();
  const auto dir = test::temp_dir() / "rec";
  ASSERT_TRUE(input::fakenect_write(dir, scene_frames()));
  auto depth = open_replay(dir);
  ASSERT_TRUE(depth);
  input::DepthTrackFn track = [](const bodytrack::DepthFrame& f) -> core::Result<std::optional<anim::BodyFrame>> {
    double mean_mm = 0;
    const glm::vec2 c = sphere_centroid(f, &mean_mm);
    if (c.x < 0) return std::optional<anim::BodyFrame>{};
    anim::BodyFrame b;
    b.time_s = f.time_s;
    // the visible cap's mean depth lies 2r/3 before the centre (a disc seen head-on): pushed back
    // by that, as a tracker pushes each joint behind the surface it sees
    const float centre_mm = float(mean_mm + 1000.0 * kSphereRadiusM * 2.0 / 3.0);
    b.positions[std::size_t(anim::BodyJoint::torso)] = bodytrack::depth_to_camera(f.intrinsics, c.x, c.y, centre_mm);
    return std::optional<anim::BodyFrame>(b);
  };
  input::TrackedBodySource bodies(std::move(depth), track, "silhouette centroid");
  EXPECT_NE(bodies.describe().find("fakenect replay"), std::string::npos) << bodies.describe();
  std::vector<anim::BodyFrame> out;
  const auto start = std::chrono::steady_clock::now();
  while (!bodies.finished() && std::chrono::steady_clock::now() < start + std::chrono::seconds(120)) {
    auto r = bodies.poll(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), out);
    ASSERT_TRUE(r) << r.error().message;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(out.size(), std::size_t(kFrames));
  EXPECT_EQ(bodies.depth_frames(), std::uint64_t(kFrames));
  ASSERT_NE(bodies.last_depth(), nullptr);
  EXPECT_EQ(bodies.last_depth()->time_s, out.back().time_s);
  for (int k = 0; k < kFrames; ++k) {
    // within the depth quantisation and the silhouette's perspective offset: 3 cm
    const glm::vec3 torso = out[std::size_t(k)][anim::BodyJoint::torso];
    EXPECT_NEAR(torso.x, sphere_centre(k).x, 0.03f) << k;
    EXPECT_NEAR(torso.z, kSphereZM, 0.03) << k;
  }
}

// A Kinect that goes away: the stand-in library (tests/freenect_synth) streams 1234 mm walls and
// fails or stalls after a set number of frames.
namespace {
input::FreenectOptions synth_options() {
  input::FreenectOptions options;
  options.library = ENGINE_SYNTH_FREENECT;
  options.max_queued = 64;
  return options;
}

// Polls `src` until it fails (or a hang guard passes); the frames delivered before.
std::vector<bodytrack::DepthFrame> poll_until_error(input::DepthSource& src, std::string& error) {
  std::vector<bodytrack::DepthFrame> frames;
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < start + std::chrono::seconds(120)) {
    auto r = src.poll(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), frames);
    if (!r) {
      error = r.error().message;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return frames;
}
}  // namespace

TEST(FreenectSynth, UnpluggedMidCaptureIsReportedOnceAndTheEngineKeepsRunning) {
  ::setenv("SYNTH_FREENECT_LOSE_AFTER", "10", 1);
  auto src = input::FreenectSource::open(synth_options());
  ASSERT_TRUE(src) << src.error().message;
  EXPECT_FALSE((*src)->replay());
  EXPECT_NE((*src)->describe().find("depth in mm"), std::string::npos) << (*src)->describe();
  // the engine's body polling over it: lost once, with the reason, and nothing thrown or hung
  ecs::Registry world;
  const auto performer = world.create();
  input::DepthTrackFn wall = [](const bodytrack::DepthFrame& f) -> core::Result<std::optional<anim::BodyFrame>> {
    anim::BodyFrame b;
    b.positions[std::size_t(anim::BodyJoint::torso)] = {0.0f, 0.0f, f.at(320, 240) * 0.001f};
    return std::optional<anim::BodyFrame>(b);
  };
  auto* source = src->get();
  world.emplace<input::BodyInput>(performer).source = std::make_unique<input::TrackedBodySource>(std::move(*src), wall);
  int warnings = 0;
  std::string said;
  core::log_set_sink([&](core::LogLevel level, std::string_view message) {
    if (level == core::LogLevel::warn) ++warnings, said = std::string(message);
  });
  std::size_t bodies = 0;
  const auto start = std::chrono::steady_clock::now();
  core::FrameTime t;
  while (std::chrono::steady_clock::now() < start + std::chrono::seconds(10)) {
    t.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    input::update_body_inputs(world, t);
    for (const auto& b : world.get<input::BodyInput>(performer).recent) {
      EXPECT_NEAR(b[anim::BodyJoint::torso].z, 1.234f, 1e-6f);
      ++bodies;
    }
    if (world.get<input::BodyInput>(performer).lost && t.time_s > 1.0) break;  // and a while after
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  core::log_set_sink(nullptr);
  const auto& in = world.get<input::BodyInput>(performer);
  EXPECT_TRUE(in.lost);
  EXPECT_NE(in.lost_reason.find("Kinect #0 lost"), std::string::npos) << in.lost_reason;
  EXPECT_EQ(warnings, 1) << said;
  EXPECT_EQ(bodies, 10u);  // every frame before the loss
  EXPECT_FALSE(source->connected());
  ::unsetenv("SYNTH_FREENECT_LOSE_AFTER");
}

TEST(FreenectSynth, StalledDeviceIsReportedLost) {
  ::setenv("SYNTH_FREENECT_STALL_AFTER", "3", 1);
  auto options = synth_options();
  options.stall_timeout_s = 0.3;
  auto src = input::FreenectSource::open(options);
  ASSERT_TRUE(src) << src.error().message;
  std::string error;
  auto frames = poll_until_error(**src, error);
  EXPECT_EQ(frames.size(), 3u);
  EXPECT_NE(error.find("no depth frame for"), std::string::npos) << error;
  EXPECT_FALSE((*src)->connected());
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames[0].at(0, 0), 1000);  // the frame number, in order
  EXPECT_EQ(frames.back().at(0, 0), 1002);
  EXPECT_EQ(frames[0].at(10, 10), 1234);
  ::unsetenv("SYNTH_FREENECT_STALL_AFTER");
}

TEST(FreenectSynth, NoDeviceOrAnIndexPastThemIsOneClearError) {
  ::setenv("SYNTH_FREENECT_DEVICES", "0", 1);
  auto r = input::FreenectSource::open(synth_options());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("no Kinect found through libfreenect"), std::string::npos) << r.error().message;
  ::setenv("SYNTH_FREENECT_DEVICES", "1", 1);
  auto options = synth_options();
  options.device_index = 1;
  r = input::FreenectSource::open(options);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("no Kinect #1 found through libfreenect: 1 device found"), std::string::npos) << r.error().message;
  ::unsetenv("SYNTH_FREENECT_DEVICES");
}
