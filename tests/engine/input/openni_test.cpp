// OpenNI2 through the real library, with the synthetic driver loaded from a private folder
// (LD_LIBRARY_PATH set by ctest) and Debian's file driver for the real .oni recording.

#include <engine/input/openni_source.hpp>

#include <engine/bodytrack/tracker.hpp>

#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>

using namespace engine;

namespace {
// The real recording in `dir` (the last .oni there), empty when there is none.
std::filesystem::path recording_path(const std::filesystem::path& dir) {
  std::filesystem::path oni;
  for (auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".oni") oni = e.path();
  return oni;
}

// The bytes of the real recording in `dir`, empty when there is none.
std::string recording_bytes(const std::filesystem::path& dir) {
  const auto oni = recording_path(dir);
  if (oni.empty()) return {};
  auto bytes = core::read_file(oni);
  return bytes ? *bytes : std::string();
}

// Polls until `frames` depth frames arrived. The deadline is only a guard against a hang: a loaded
// machine may deliver the device's 30 frames a second late, and the test must still pass there.
void pump_until(input::OpenNiSource& s, std::size_t frames) {
  std::vector<anim::BodyFrame> out;
  auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (s.depth_frames() < frames && std::chrono::steady_clock::now() < end) {
    if (!s.poll(0.0, out)) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}
}  // namespace

TEST(OpenNi, EnumeratesOpensAndStreamsTheSyntheticDevice) {
  auto devices = input::openni_devices();
  ASSERT_TRUE(devices) << devices.error().message;
  bool found = false;
  for (const auto& d : *devices) found = found || d.uri == "synth://depth";
  ASSERT_TRUE(found) << "the synthetic driver did not load (LD_LIBRARY_PATH must point at the private OpenNI2 folder)";
  auto src = input::OpenNiSource::open("");  // any device
  ASSERT_TRUE(src) << src.error().message;
  pump_until(**src, 8);
  EXPECT_GE((*src)->depth_frames(), 8u);
  EXPECT_EQ((*src)->depth_width(), 320);
  EXPECT_EQ((*src)->depth_height(), 240);
  auto c = (*src)->last_centre_depth_mm();
  EXPECT_TRUE(c == 1500 || c == 2000 + 10 * 120) << c;  // the square or the ramp under it
  EXPECT_TRUE((*src)->connected());
  EXPECT_FALSE((*src)->has_skeleton_tracker());  // no NiTE2 in Debian: depth only (said once per process)
  std::vector<anim::BodyFrame> bodies;
  EXPECT_TRUE((*src)->poll(0.0, bodies));
  EXPECT_TRUE(bodies.empty());
}

TEST(OpenNi, MissingRecordingOrDeviceIsAClearError) {
  auto r = input::OpenNiSource::open("/no/such/recording.oni");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("/no/such/recording.oni"), std::string::npos);
  EXPECT_FALSE(input::OpenNiSource::open("usb://no-such-device"));
  // a FIFO or a folder named like a recording is refused, not handed to OpenNI's file driver
  auto dir = engine::test::temp_dir();
  ASSERT_EQ(::mkfifo((dir / "live.oni").c_str(), 0600), 0);
  std::filesystem::create_directory(dir / "folder.oni");
  for (const char* name : {"live.oni", "folder.oni"}) {
    auto bad = input::OpenNiSource::open((dir / name).string());
    ASSERT_FALSE(bad) << name;
    EXPECT_NE(bad.error().message.find(name), std::string::npos) << bad.error().message;
    EXPECT_NE(bad.error().message.find("not a regular file"), std::string::npos) << bad.error().message;
  }
}

TEST(OpenNi, RealOniRecordingPlaysEveryDepthFrame) {
  ENGINE_REQUIRE_DATA(dir, "openni_oni");
  const auto oni = recording_path(dir);
  ASSERT_FALSE(oni.empty());
  auto src = input::OpenNiSource::open(oni.string());
  ASSERT_TRUE(src) << src.error().message;
  std::vector<anim::BodyFrame> out;
  auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);  // a hang guard, not a timing
  while (!(*src)->finished() && std::chrono::steady_clock::now() < end) {
    ASSERT_TRUE((*src)->poll(0.0, out));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ((*src)->depth_frames(), 12u);  // the data README: 12 depth frames
  EXPECT_EQ((*src)->depth_width(), 640);
  EXPECT_TRUE((*src)->finished());
}

// found by a sweep (2026-12-25): OpenNI2's file driver crashes on a path with any byte past
// ASCII, so a good recording in a folder named "Müller" was refused as damaged (its check process
// killed by SIGSEGV); it is opened through an ASCII link, removed when the source closes
TEST(OpenNi, ARecordingWhosePathIsNotAsciiPlays) {
  ENGINE_REQUIRE_DATA(dir, "openni_oni");
  const auto oni = recording_path(dir);
  ASSERT_FALSE(oni.empty());
  const auto folder = test::temp_dir() / "M\xc3\xbcller \xe9t\xe9";  // UTF-8 and a Latin-1 byte
  std::filesystem::create_directories(folder);
  const auto copy = folder / "r\xc3\xa9" "cit.oni";
  std::filesystem::copy_file(oni, copy);
  std::filesystem::path link_dir;
  {
    auto src = input::OpenNiSource::open(copy.string());
    ASSERT_TRUE(src) << src.error().message;
    EXPECT_NE((*src)->describe().find(copy.string()), std::string::npos) << (*src)->describe();  // the recording, not its link
    std::vector<anim::BodyFrame> out;
    auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);  // a hang guard, not a timing
    while (!(*src)->finished() && std::chrono::steady_clock::now() < end) {
      ASSERT_TRUE((*src)->poll(0.0, out));
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    EXPECT_EQ((*src)->depth_frames(), 12u);
  }
  EXPECT_TRUE(std::filesystem::exists(copy));  // the recording itself is untouched
}

TEST(OpenNiUnplug, DisconnectIsReportedAndPollFails) {
  // run with SYNTH_DEPTH_DISCONNECT_AFTER set: the device vanishes after that many frames
  auto src = input::OpenNiSource::open("synth://depth");
  ASSERT_TRUE(src) << src.error().message;
  std::vector<anim::BodyFrame> out;
  bool failed = false;
  auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);  // a hang guard, not a timing
  while (!failed && std::chrono::steady_clock::now() < end) {
    failed = !(*src)->poll(0.0, out);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(failed);
  EXPECT_FALSE((*src)->connected());
  EXPECT_GE((*src)->depth_frames(), 1u);
}

TEST(OpenNiNite, BodiesFromTheUserTrackerWhenNiteIsInstalled) {
  // run with a libNiTE2.so on the library path (CI: the test stand-in in tests/openni_synth)
  auto src = input::OpenNiSource::open("synth://depth");
  ASSERT_TRUE(src) << src.error().message;
  ASSERT_TRUE((*src)->has_skeleton_tracker());
  std::vector<anim::BodyFrame> out;
  for (int k = 0; k < 5; ++k) ASSERT_TRUE((*src)->poll(double(k) / 30.0, out));
  ASSERT_GE(out.size(), 3u);  // the first frame only starts tracking
  const auto& b = out.back();
  EXPECT_NEAR(b[anim::BodyJoint::head].y, 0.7f, 1e-5f);  // millimetres became metres
  EXPECT_NEAR(b[anim::BodyJoint::torso].z, 2.5f, 1e-5f);
  EXPECT_FLOAT_EQ(b.conf(anim::BodyJoint::left_hand), 0.5f);
  EXPECT_LT(b[anim::BodyJoint::left_shoulder].x, b[anim::BodyJoint::right_shoulder].x);
  EXPECT_NE(out[out.size() - 2][anim::BodyJoint::right_hand].x, b[anim::BodyJoint::right_hand].x);  // waving
}

TEST(OpenNi, DamagedRecordingsAreRefusedBeforeOpenNiReadsThem) {
  // OpenNI's file driver trusts every size in a recording: cut or damaged copies of a real one
  // crashed it. Each is refused with the byte offset of the first bad record instead.
  ENGINE_REQUIRE_DATA(dir, "openni_oni");
  const auto good = recording_bytes(dir);
  ASSERT_FALSE(good.empty()) << "no readable .oni in " << dir;
  const auto tmp = engine::test::temp_dir();
  struct Damage {
    const char* name;
    std::string bytes;
    const char* says;
  };
  auto with = [&](std::size_t at, std::string_view bytes) {
    auto b = good;
    b.replace(at, bytes.size(), bytes);
    return b;
  };
  const std::vector<Damage> cases = {
      {"cut.oni", good.substr(0, good.size() / 2 + 7), "runs past the end"},
      {"cut_header.oni", good.substr(0, 24 + 10), "cut short"},
      {"no_mark.oni", with(100, "XXXX"), "byte 100: not a record"},
      {"huge_fields.oni", with(24 + 12, std::string("\xff\xff\xff\x7f", 4)), "byte 24: a record of"},
      {"tiny_fields.oni", with(24 + 12, std::string("\x04\0\0\0", 4)), "byte 24: a record of"},
      {"not_oni.oni", with(0, "XX10"), "no NI10 header"},
      {"empty.oni", "", "no NI10 header"},
  };
  for (const auto& c : cases) {
    ASSERT_TRUE(core::write_file_atomic(tmp / c.name, c.bytes));
    auto r = input::OpenNiSource::open((tmp / c.name).string());
    ASSERT_FALSE(r) << c.name;
    EXPECT_NE(r.error().message.find(c.name), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(c.says), std::string::npos) << c.name << ": " << r.error().message;
  }
}

TEST(OpenNi, RecordingsThatCrashTheFileDriverAreRefusedNotFatal) {
  // Damage inside records, every size still consistent: oni_check passes these, and OpenNI's file
  // driver then crashes on some (a read past its buffers) and decodes short frames from others.
  // Each recording is read once in a check process first (engine_oni_probe), so this process
  // survives all of them: a crashed check is a refusal naming the file, the rest play.
  ENGINE_REQUIRE_DATA(dir, "openni_oni");
  const auto good = recording_bytes(dir);
  ASSERT_FALSE(good.empty()) << "no readable .oni in " << dir;
  struct Record {
    std::size_t body, end;  // the bytes after the 28-byte record header
  };
  std::vector<Record> records;
  for (std::size_t at = 24; at + 28 <= good.size();) {
    auto u32 = [&](std::size_t o) {
      std::uint32_t v = 0;
      std::memcpy(&v, good.data() + o, 4);
      return std::size_t(v);
    };
    const std::size_t end = at + u32(at + 12) + u32(at + 16);
    if (end > at + 28) records.push_back({at + 28, end});
    at = end;
  }
  ASSERT_GT(records.size(), 20u);
  const auto tmp = engine::test::temp_dir();
  std::mt19937 rng(1);
  int refused_damaged = 0, played = 0;
  for (int k = 0; k < 40; ++k) {
    auto bytes = good;
    const Record r = records[rng() % records.size()];
    for (std::uint32_t n = 1 + rng() % 4; n > 0; --n) bytes[r.body + rng() % (r.end - r.body)] = char(rng() % 256);
    const auto path = tmp / ("damaged_" + std::to_string(k) + ".oni");
    ASSERT_TRUE(core::write_file_atomic(path, bytes));
    auto src = input::OpenNiSource::open(path.string());
    if (!src) {
      EXPECT_NE(src.error().message.find(path.filename().string()), std::string::npos) << src.error().message;
      refused_damaged += src.error().message.find("damaged recording") != std::string::npos;
      continue;
    }
    std::vector<anim::BodyFrame> out;
    for (int poll = 0; poll < 200 && !(*src)->finished(); ++poll)
      if (!(*src)->poll(0.0, out)) break;
    EXPECT_LE((*src)->depth_frames(), 12u) << path;
    ++played;
  }
  // with this seed: about a quarter crash the driver or decode a short frame, the rest play or
  // are refused by OpenNI itself
  EXPECT_GE(refused_damaged, 5);
  EXPECT_GE(played, 10);
}

TEST(OpenNi, ARecordingWhoseDriverStopsDeliveringFramesEndsInsteadOfWaitingForever) {
  // The record type of the first frame record (type 10, "new data") set to 0xffff: every size
  // is consistent and the check process reads the frames before it, so the recording opens; the
  // file driver then delivers nothing after it while the header still counts 12 frames. Every
  // later wait would time out for ever (the audit's hang of `bodytrack show`); the source ends
  // after a few seconds with no frame instead.
  ENGINE_REQUIRE_DATA(dir, "openni_oni");
  auto bytes = recording_bytes(dir);
  ASSERT_FALSE(bytes.empty()) << "no readable .oni in " << dir;
  auto u32 = [&](std::size_t o) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + o, 4);
    return v;
  };
  std::size_t first_frame = 0;
  for (std::size_t at = 24; at + 28 <= bytes.size() && !first_frame; at += std::size_t(u32(at + 12)) + u32(at + 16))
    if (u32(at + 4) == 10) first_frame = at;
  ASSERT_NE(first_frame, 0u);
  const std::uint32_t bad = 0xffff;
  std::memcpy(bytes.data() + first_frame + 4, &bad, 4);
  const auto path = engine::test::temp_dir() / "stops.oni";
  ASSERT_TRUE(core::write_file_atomic(path, bytes));
  auto src = input::OpenNiSource::open(path.string());
  ASSERT_TRUE(src) << src.error().message;
  std::vector<anim::BodyFrame> out;
  int polls = 0;
  for (; polls < 1000 && !(*src)->finished(); ++polls) ASSERT_TRUE((*src)->poll(0.0, out));
  EXPECT_TRUE((*src)->finished()) << "still waiting after " << polls << " polls";
  EXPECT_LT((*src)->depth_frames(), 12u);
}

TEST(OpenNi, ARecordingNoFrameOfWhichCanBeReadIsRefusedWhateverItsName) {
  // The second audit's cases (2026-12-18): the depth node's frame records with their fields
  // zeroed, so the file driver reads none of the 12 frames it counts (the source played 24 empty
  // frames and exited 0; with the RequiredDataSize property overwritten the same way the driver
  // held a lock the engine's reads then waited on for ever); and a damaged recording named .rec
  // or .ONI skipped every check because only ".oni" names were taken for recordings.
  ENGINE_REQUIRE_DATA(dir, "openni_oni");
  const auto good = recording_bytes(dir);
  ASSERT_FALSE(good.empty()) << "no readable .oni in " << dir;
  auto u32 = [&](std::size_t o) {
    std::uint32_t v = 0;
    std::memcpy(&v, good.data() + o, 4);
    return std::size_t(v);
  };
  auto zeroed = good;
  int depth_frames = 0;
  for (std::size_t at = 24; at + 28 <= good.size(); at += u32(at + 12) + u32(at + 16))
    if (u32(at + 4) == 10 && u32(at + 8) == 2) {  // new data, the depth node
      std::fill(zeroed.begin() + long(at + 20), zeroed.begin() + long(at + u32(at + 12)), '\0');
      ++depth_frames;
    }
  ASSERT_EQ(depth_frames, 12);
  const auto tmp = engine::test::temp_dir();
  for (const char* name : {"nothing_readable.oni", "nothing_readable.ONI", "nothing_readable.rec"}) {
    const auto path = tmp / name;
    ASSERT_TRUE(core::write_file_atomic(path, zeroed));
    auto src = input::OpenNiSource::open(path.string());
    ASSERT_FALSE(src) << name << " opened";
    EXPECT_NE(src.error().message.find(path.string() + ": damaged recording: OpenNI's file driver reads none of its depth frames"),
              std::string::npos)
        << src.error().message;
  }
}

namespace {
// A stand-in depth tracker: the head at the nearest pixel (the synthetic device's square).
input::DepthTrackFn nearest_pixel_tracker() {
  return [](const bodytrack::DepthFrame& f) -> core::Result<std::optional<anim::BodyFrame>> {
    std::size_t best = f.mm.size();
    for (std::size_t i = 0; i < f.mm.size(); ++i)
      if (f.mm[i] && (best == f.mm.size() || f.mm[i] < f.mm[best])) best = i;
    if (best == f.mm.size()) return std::optional<anim::BodyFrame>{};
    anim::BodyFrame b;
    b.positions[std::size_t(anim::BodyJoint::head)] =
        bodytrack::depth_to_camera(f.intrinsics, float(best % std::size_t(f.width())), float(best / std::size_t(f.width())), f.mm[best]);
    return std::optional<anim::BodyFrame>(b);
  };
}
}  // namespace

TEST(OpenNi, DepthFramesInMillimetresWithTheStreamsIntrinsics) {
  auto src = input::OpenNiDepthSource::open("synth://depth");
  ASSERT_TRUE(src) << src.error().message;
  EXPECT_FALSE((*src)->sensor().has_skeleton_tracker());
  std::vector<bodytrack::DepthFrame> frames;
  const auto start = std::chrono::steady_clock::now();
  while (frames.size() < 6 && std::chrono::steady_clock::now() < start + std::chrono::seconds(120)) {
    const double now_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    auto r = (*src)->poll(now_s, frames);
    ASSERT_TRUE(r) << r.error().message;
    for (const auto& f : frames) EXPECT_LE(f.time_s, now_s + 1e-9);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GE(frames.size(), 6u);
  // the synthetic driver's fields of view (58.1 x 45.3 degrees) at 320x240: f = (w / 2) / tan(fov / 2)
  const double fx = 160.0 / std::tan(1.0144686 / 2.0), fy = 120.0 / std::tan(0.7898090 / 2.0);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto& f = frames[k];
    ASSERT_EQ(f.width(), 320);
    ASSERT_EQ(f.height(), 240);
    EXPECT_NEAR(f.intrinsics.fx, fx, 0.01);
    EXPECT_NEAR(f.intrinsics.fy, fy, 0.01);
    EXPECT_TRUE(bodytrack::depth_frame_check(f, "synth"));
    if (k > 0) {
      EXPECT_GE(f.time_s, frames[k - 1].time_s);
    }
    // the driver's picture: a ramp of 2000 + 10 y mm, a 40 x 40 square at 1500 mm in rows 100..139
    EXPECT_EQ(f.at(5, 10), 2000 + 10 * 10);
    EXPECT_EQ(f.at(319, 230), 2000 + 10 * 230);
    int square = 0;
    for (int x = 0; x < 320; ++x) square += f.at(x, 120) == 1500;
    EXPECT_EQ(square, 40) << k;
  }
}

TEST(OpenNi, RealOniRecordingAsDepthFramesPlaysEveryFrameAtItsPace) {
  ENGINE_REQUIRE_DATA(dir, "openni_oni");
  const auto oni = recording_path(dir);
  ASSERT_FALSE(oni.empty());
  auto src = input::OpenNiDepthSource::open(oni.string());
  ASSERT_TRUE(src) << src.error().message;
  std::vector<bodytrack::DepthFrame> frames;
  // a stepped clock, 100 Hz: frames come out as the clock passes their recorded times
  double now_s = 0.0;
  while (!(*src)->finished() && now_s < 60.0) {
    const std::size_t before = frames.size();
    auto r = (*src)->poll(now_s, frames);
    ASSERT_TRUE(r) << r.error().message;
    for (std::size_t k = before; k < frames.size(); ++k) EXPECT_LE(frames[k].time_s, now_s);
    now_s += 0.01;
  }
  ASSERT_EQ(frames.size(), 12u);  // the data README: 12 depth frames
  EXPECT_EQ(frames[0].width(), 640);
  EXPECT_DOUBLE_EQ(frames[0].time_s, 0.0);  // the first frame plays at the first poll
  const double span = frames.back().time_s - frames.front().time_s;
  EXPECT_GT(span, 0.2) << "11 intervals of a 30 Hz recording, not all at once";
  std::size_t readings = 0;
  for (auto v : frames[5].mm) readings += v > 0 && v < 10000;
  EXPECT_GT(readings, frames[5].mm.size() / 4);
}

TEST(OpenNi, TheRealRecordingsStillRoomHasNobodyInItForTheUserDetection) {
  // The real recording is 12 frames of a room with nobody in it. Its furniture makes a region of
  // a person's size, which the tracker judging each frame alone can take for a weak body; with
  // user detection (as the engine's sensor sources track), nothing in it moves, so no body.
  ENGINE_REQUIRE_DATA(dir, "openni_oni");
  const auto model = test::source_dir() / "assets/bodytrack/body_parts.forest";
  if (!std::filesystem::exists(model)) GTEST_SKIP() << "no shipped tracker model at " << model;
  const auto oni = recording_path(dir);
  ASSERT_FALSE(oni.empty());
  auto src = input::OpenNiDepthSource::open(oni.string());
  ASSERT_TRUE(src) << src.error().message;
  bodytrack::TrackerOptions o;
  o.detect_by_motion = true;
  auto tracker = bodytrack::BodyTracker::load(model, o);
  ASSERT_TRUE(tracker) << tracker.error().to_string();
  std::vector<bodytrack::DepthFrame> frames;
  for (double now_s = 0.0; !(*src)->finished() && now_s < 60.0; now_s += 0.01) ASSERT_TRUE((*src)->poll(now_s, frames));
  ASSERT_EQ(frames.size(), 12u);
  int person_sized = 0, bodies = 0;
  for (const auto& f : frames) {
    auto body = tracker->track(f);
    ASSERT_TRUE(body) << body.error().to_string();
    bodies += body->has_value() ? 1 : 0;
    person_sized += bodytrack::person_segment(f).has_value() ? 1 : 0;  // metric: any resolution
  }
  EXPECT_GT(person_sized, 6) << "the room's furniture no longer makes a person-sized region: this test checks nothing";
  EXPECT_EQ(bodies, 0);
}

TEST(OpenNi, DepthTrackerGivesBodiesWhenNiteIsAbsent) {
  // no NiTE2 on this process's path: automatic picks the depth tracker, nite is refused
  ASSERT_FALSE(input::openni_nite_available());
  int made = 0;
  input::DepthTrackerFactory factory = [&]() -> core::Result<input::DepthTrackFn> {
    ++made;
    return nearest_pixel_tracker();
  };
  auto src = input::openni_body_source("synth://depth", input::BodyTracking::automatic, factory);
  ASSERT_TRUE(src) << src.error().message;
  EXPECT_EQ(made, 1);
  auto* tracked = dynamic_cast<input::TrackedBodySource*>(src->get());
  ASSERT_NE(tracked, nullptr) << (*src)->describe();
  std::vector<anim::BodyFrame> bodies;
  const auto start = std::chrono::steady_clock::now();
  while (bodies.size() < 3 && std::chrono::steady_clock::now() < start + std::chrono::seconds(120)) {
    ASSERT_TRUE((*src)->poll(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), bodies));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GE(bodies.size(), 3u);
  EXPECT_NEAR(bodies.back()[anim::BodyJoint::head].z, 1.5f, 1e-6f);  // the square, in metres
  ASSERT_NE(tracked->last_depth(), nullptr);
  EXPECT_EQ(tracked->last_depth()->width(), 320);

  auto nite = input::openni_body_source("synth://depth", input::BodyTracking::nite, factory);
  ASSERT_FALSE(nite);
  EXPECT_NE(nite.error().message.find("libNiTE2.so is not installed"), std::string::npos) << nite.error().message;
  EXPECT_EQ(made, 1);  // the depth tracker was not made for nite

  // no tracker either (e.g. its model is missing): depth only, as without the depth tracker
  input::DepthTrackerFactory missing = []() -> core::Result<input::DepthTrackFn> {
    return core::fail(core::ErrorCode::not_found, "body_parts.forest: not found");
  };
  auto depth_only = input::openni_body_source("synth://depth", input::BodyTracking::automatic, missing);
  ASSERT_TRUE(depth_only) << depth_only.error().message;
  EXPECT_NE(dynamic_cast<input::OpenNiSource*>(depth_only->get()), nullptr);
  auto asked = input::openni_body_source("synth://depth", input::BodyTracking::depth, missing);
  ASSERT_FALSE(asked);
  EXPECT_NE(asked.error().message.find("body_parts.forest"), std::string::npos);
}

TEST(OpenNiNite, TheUserChoosesNiteOrTheDepthTracker) {
  // with libNiTE2.so on the path: automatic keeps NiTE2, depth is honoured
  ASSERT_TRUE(input::openni_nite_available());
  auto factory = []() -> core::Result<input::DepthTrackFn> { return nearest_pixel_tracker(); };
  auto nite = input::openni_body_source("synth://depth", input::BodyTracking::automatic, factory);
  ASSERT_TRUE(nite) << nite.error().message;
  auto* sensor = dynamic_cast<input::OpenNiSource*>(nite->get());
  ASSERT_NE(sensor, nullptr);
  EXPECT_TRUE(sensor->has_skeleton_tracker());
  nite->reset();
  auto depth = input::openni_body_source("synth://depth", input::BodyTracking::depth, factory);
  ASSERT_TRUE(depth) << depth.error().message;
  EXPECT_NE(dynamic_cast<input::TrackedBodySource*>(depth->get()), nullptr);
}
