#include <engine/assets/kinect_datasets.hpp>

#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/input_formats.hpp>
#include <engine/assets/labels.hpp>
#include <engine/assets/text.hpp>
#include <engine/core/fs.hpp>

#include "text_scan.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>

namespace engine::assets {
namespace {

using anim::BodyFrame;
using anim::BodyStream;
using anim::kBodyJoints;

// Kinect SDK (NUI) 0-based joint index for each NiTE joint, in NiTE order.
constexpr std::array<int, kBodyJoints> kFromKinectSdk = {3, 2, 4, 8, 5, 9, 7, 11, 1, 12, 16, 13, 17, 14, 18};
// MSR Action3D 0-based joint index for each NiTE joint.
constexpr std::array<int, kBodyJoints> kFromMsr = {19, 2, 0, 1, 7, 8, 11, 12, 3, 4, 5, 13, 14, 15, 16};

const float kNan = std::numeric_limits<float>::quiet_NaN();
/// Confidence given to an MSR Action3D joint reported at 0 whose position is there: what NiTE and
/// our hand-set Kinect simulator give a joint the tracker inferred rather than saw (0.5; the
/// sensor models fitted from MSR's raw files keep its near-0 values for their simulated copies).
/// At 0.05 the search treated MSR's necks, spines and feet as missing, and every speed (measured
/// from the torso) with them; their positions are as good as other low-confidence joints'
/// (validation top-1 0.530 -> 0.548, docs/RETRIEVAL.md).
constexpr float kMsrInferredConfidence = 0.5f;
/// UTKinect frame numbers above this are not a recording (30 fps for over a year).
constexpr float kMaxFrameNumber = 1e9f;

// Whitespace-separated numbers of one line; NaN tokens allowed (returned as NaN) when nan_ok.
core::Result<std::vector<float>> line_numbers(std::string_view line, const std::string& file, int line_no, bool nan_ok) {
  std::vector<float> out;
  detail::Scanner s(line);
  for (auto t = s.next(); !t.text.empty(); t = s.next()) {
    auto v = detail::parse_number<float>(t.text);
    if (!v) {
      std::string low;
      for (char c : t.text) low += char(std::tolower(static_cast<unsigned char>(c)));
      if (nan_ok && low == "nan") {
        out.push_back(kNan);
        continue;
      }
      return core::fail(core::ErrorCode::parse_error, "{}:{}: '{}' is not a number{}", file, line_no, excerpt(t.text),
                        detail::parse_number<double>(t.text) ? " a float can hold" : "");
    }
    out.push_back(*v);
  }
  return out;
}

template <typename Fn>
core::Status for_each_line(std::string_view text, Fn&& fn) {
  detail::LineReader lines(text);
  std::string_view line;
  int line_no = 0;
  while (lines.next(line, line_no)) {
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    ENGINE_TRY_STATUS(fn(line, line_no));
  }
  return {};
}

void set_joint(BodyFrame& f, std::size_t j, float x, float y, float z, float c) {
  bool finite = std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
  bool zero = x == 0.0f && y == 0.0f && z == 0.0f;
  if (!finite || zero || c <= 0.0f) {
    f.positions[j] = glm::vec3(kNan);
    f.confidence[j] = 0.0f;
  } else {
    f.positions[j] = glm::vec3(x, y, z);
    f.confidence[j] = std::min(c, 1.0f);
  }
}

core::Status add_label_meta(BodyStream& s, const std::filesystem::path& path) {
  ENGINE_TRY(rows, labels_for_file(path));
  if (rows.empty()) return {};
  const auto& r = rows.front();
  if (rows.size() == 1) s.set_meta("label", r.label);
  if (auto it = r.columns.find("subject"); it != r.columns.end()) s.set_meta("subject", it->second);
  if (auto it = r.columns.find("description"); it != r.columns.end() && rows.size() == 1)
    s.set_meta("description", it->second);
  return {};
}

// UTKinect rows (frame number, 20 joints x 3) into stream.frames.
core::Status utkinect_frames(BodyStream& stream, std::string_view text, const std::string& file) {
  text = core::without_bom(text);
  std::set<long> seen_frames;
  double last_t = -1.0;
  auto st = for_each_line(text, [&](std::string_view line, int line_no) -> core::Status {
    auto v = line_numbers(line, file, line_no, true);
    if (!v) return core::unexpected(v.error());
    if (v->size() != 61)
      return core::fail(core::ErrorCode::parse_error, "{}:{}: expected 61 values (frame + 20 joints x 3), found {}", file,
                        line_no, v->size());
    float fnum = (*v)[0];
    if (!std::isfinite(fnum) || fnum < 0 || fnum > kMaxFrameNumber)
      return core::fail(core::ErrorCode::parse_error, "{}:{}: bad frame number {} (not in [0, {}])", file, line_no, fnum,
                        kMaxFrameNumber);
    long frame = long(fnum);
    if (!seen_frames.insert(frame).second) return {};  // tracker stored two skeletons for one frame: keep the first
    double t = double(frame) / 30.0;
    if (t <= last_t)
      return core::fail(core::ErrorCode::parse_error, "{}:{}: frame {} is not after the previous frame", file, line_no,
                        frame);
    last_t = t;
    BodyFrame f;
    f.time_s = t;
    for (std::size_t j = 0; j < kBodyJoints; ++j) {
      auto k = std::size_t(kFromKinectSdk[j]);
      set_joint(f, j, (*v)[1 + 3 * k], (*v)[2 + 3 * k], (*v)[3 + 3 * k], 1.0f);
    }
    stream.frames.push_back(f);
    return {};
  });
  if (!st) return st;
  if (stream.frames.empty()) return core::fail(core::ErrorCode::parse_error, "{}: no skeleton rows", file);
  return {};
}

std::string file_name_of(const std::string& file) { return std::filesystem::path(file).filename().string(); }

}  // namespace

core::Result<BodyStream> utkinect_parse(std::string_view text, const std::string& file) {
  BodyStream stream;
  stream.set_meta("source", "utkinect");
  stream.set_meta("file", file_name_of(file));
  ENGINE_TRY_STATUS(utkinect_frames(stream, text, file));
  stream.set_meta("fps", "30");
  return stream;
}

core::Result<BodyStream> utkinect_load(const std::filesystem::path& path) {
  auto text = core::read_file(path);
  if (!text) return core::unexpected(text.error());
  BodyStream stream;
  stream.set_meta("source", "utkinect");
  stream.set_meta("file", path.filename().string());
  ENGINE_TRY_STATUS(utkinect_frames(stream, *text, path.string()));
  ENGINE_TRY(rows, labels_for_file(path));
  for (const auto& r : rows) {
    auto s = r.columns.count("start_frame") ? detail::parse_number<double>(r.columns.at("start_frame")) : std::nullopt;
    auto e = r.columns.count("end_frame") ? detail::parse_number<double>(r.columns.at("end_frame")) : std::nullopt;
    if (!s || !e) continue;  // e.g. s10_e02 carry: NaN NaN, no segment
    stream.meta.emplace_back("segment", fmt::format("{} {:.3f} {:.3f}", r.label, *s / 30.0, *e / 30.0));
  }
  if (!rows.empty() && rows.front().columns.count("subject")) stream.set_meta("subject", rows.front().columns.at("subject"));
  stream.set_meta("fps", "30");
  return stream;
}

core::Result<BodyStream> msr3d_load(const std::filesystem::path& path) {
  auto text = core::read_file(path);
  if (!text) return core::unexpected(text.error());
  auto stream = msr3d_parse(*text, path.string());
  if (!stream) return stream;
  ENGINE_TRY_STATUS(add_label_meta(*stream, path));
  return stream;
}

core::Result<BodyStream> msr3d_parse(std::string_view text, const std::string& file) {
  text = core::without_bom(text);
  std::vector<std::array<float, 4>> joints;
  auto st = for_each_line(text, [&](std::string_view line, int line_no) -> core::Status {
    auto v = line_numbers(line, file, line_no, true);
    if (!v) return core::unexpected(v.error());
    if (v->size() != 4)
      return core::fail(core::ErrorCode::parse_error, "{}:{}: expected 4 values (x y z confidence), found {}", file,
                        line_no, v->size());
    // a confidence is a number in [0, 1] (a NaN one would pass as "inferred"); a position may be
    // nan (that joint is missing)
    if (!((*v)[3] >= 0.0f && (*v)[3] <= 1.0f))
      return core::fail(core::ErrorCode::parse_error, "{}:{}: confidence {} outside [0, 1]", file, line_no, (*v)[3]);
    joints.push_back({(*v)[0], (*v)[1], (*v)[2], (*v)[3]});
    return {};
  });
  if (!st) return core::unexpected(st.error());
  if (joints.empty()) return core::fail(core::ErrorCode::parse_error, "{}: no joint lines (x y z confidence)", file);
  if (joints.size() % 20 != 0)
    return core::fail(core::ErrorCode::parse_error, "{}: {} joint lines is not a whole number of 20-joint frames", file,
                      joints.size());
  bool any = false;
  for (const auto& j : joints) any = any || j[0] != 0.0f || j[1] != 0.0f || j[2] != 0.0f;
  if (!any) return core::fail(core::ErrorCode::parse_error, "{}: every joint is zero (no skeleton recorded)", file);
  BodyStream stream;
  stream.set_meta("source", "msr_action3d");
  stream.set_meta("file", file_name_of(file));
  stream.set_meta("fps", "15");
  for (std::size_t f = 0; f < joints.size() / 20; ++f) {
    BodyFrame bf;
    bf.time_s = double(f) / 15.0;
    for (std::size_t j = 0; j < kBodyJoints; ++j) {
      const auto& q = joints[f * 20 + std::size_t(kFromMsr[j])];
      // MSR's tracker reports 0 for joints it inferred rather than saw (neck, spine and feet in
      // almost every frame); their positions are still its estimates, so they are kept as inferred.
      float c = q[3] > 0.0f ? q[3] : kMsrInferredConfidence;
      set_joint(bf, j, q[0], q[1], q[2], c);
    }
    stream.frames.push_back(bf);
  }
  return stream;
}

core::Result<BodyStream> msrc12_load(const std::filesystem::path& path) {
  auto text = core::read_file(path);
  if (!text) return core::unexpected(text.error());
  auto stream = msrc12_parse(*text, path.string());
  if (!stream) return stream;
  // Gesture tags: one time point per repetition, in the Xbox performance-counter clock.
  auto tags = path;
  tags.replace_extension(".tagstream");
  if (auto tag_text = core::read_file(tags)) ENGINE_TRY_STATUS(msrc12_add_tags(*stream, *tag_text, tags.string()));
  ENGINE_TRY_STATUS(add_label_meta(*stream, path));
  return stream;
}

core::Result<BodyStream> msrc12_parse(std::string_view text, const std::string& file) {
  text = core::without_bom(text);
  BodyStream stream;
  stream.set_meta("source", "msrc12");
  stream.set_meta("file", file_name_of(file));
  stream.set_meta("fps", "30");
  double t0 = std::numeric_limits<double>::quiet_NaN();
  double last = -std::numeric_limits<double>::infinity();
  auto st = for_each_line(text, [&](std::string_view line, int line_no) -> core::Status {
    auto v = line_numbers(line, file, line_no, false);
    if (!v) return core::unexpected(v.error());
    if (v->size() != 81)
      return core::fail(core::ErrorCode::parse_error, "{}:{}: expected 81 values (time + 20 joints x 4), found {}", file,
                        line_no, v->size());
    double us = (*v)[0];
    if (std::isnan(t0)) t0 = us;
    double t = (us - t0) * 1e-6;
    if (t <= last)
      return core::fail(core::ErrorCode::parse_error, "{}:{}: time does not increase", file, line_no);
    last = t;
    for (std::size_t k = 0; k < 20; ++k)  // each joint's tracking flag: 1 tracked, 0 not
      if (const float w = (*v)[4 + 4 * k]; !(w >= 0.0f && w <= 1.0f))
        return core::fail(core::ErrorCode::parse_error, "{}:{}: joint {}'s tracking value {} outside [0, 1]", file, line_no, k + 1, w);
    BodyFrame f;
    f.time_s = t;
    for (std::size_t j = 0; j < kBodyJoints; ++j) {
      auto k = std::size_t(kFromKinectSdk[j]);
      set_joint(f, j, (*v)[1 + 4 * k], (*v)[2 + 4 * k], (*v)[3 + 4 * k], (*v)[4 + 4 * k] > 0.0f ? 1.0f : 0.0f);
    }
    stream.frames.push_back(f);
    return {};
  });
  if (!st) return core::unexpected(st.error());
  if (stream.frames.empty()) return core::fail(core::ErrorCode::parse_error, "{}: no rows", file);
  stream.set_meta("time_origin_us", fmt::format("{:.0f}", t0));
  return stream;
}

core::Status msrc12_add_tags(BodyStream& stream, std::string_view tag_text, const std::string& tags_file) {
  auto t0 = detail::parse_number<double>(stream.meta_value("time_origin_us"));
  if (!t0) return core::fail(core::ErrorCode::invalid_argument, "{}: the stream has no time_origin_us", tags_file);
  return for_each_line(tag_text, [&](std::string_view line, int ln) -> core::Status {
    if (line.rfind("XQPCTick", 0) == 0) return {};
    auto semi = line.find(';');
    auto tick = detail::parse_number<double>(line.substr(0, semi));
    if (!tick)
      return core::fail(core::ErrorCode::parse_error, "{}:{}: bad tag tick '{}'", tags_file, ln, excerpt(line.substr(0, semi)));
    double us = std::floor((*tick * 1000.0 + 49875.0 / 2.0) / 49875.0);
    stream.meta.emplace_back("tag", fmt::format("{:.3f}", (us - *t0) * 1e-6));
    return {};
  });
}

namespace {

// How many numbers the file's first line that holds something is made of (read alone, at most
// 64 KiB: the file is read again to load it); 0 when it holds anything but numbers (a comma, a
// word), as a body stream's header or a DeepMimic motion does.
int first_line_numbers(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return 0;
  std::string line;
  char c = 0;
  while (line.size() < 65536 && in.get(c)) {
    if (c == '\n') {
      if (line.find_first_not_of(" \t\r") != std::string::npos) break;
      line.clear();
      continue;
    }
    line.push_back(c);
  }
  std::string_view first = core::without_bom(line);
  detail::Scanner s(first);
  int n = 0;
  for (auto tok = s.next(); !tok.text.empty(); tok = s.next()) {
    std::string low;
    for (char ch : tok.text) low += char(std::tolower(static_cast<unsigned char>(ch)));
    if (!detail::parse_number<double>(tok.text) && low != "nan") return 0;
    ++n;
  }
  return n;
}

}  // namespace

std::optional<KinectDataset> kinect_dataset_detect(const std::filesystem::path& path) {
  std::string name = path.filename().string();
  const std::string ext = extension_lower(path);
  if (name.rfind("joints_s", 0) == 0 && ext == ".txt") return KinectDataset::utkinect;
  // MSR's files are .txt: a body stream of one's own named "..._skeleton.csv" is not one
  if ((name.find("skeleton3D") != std::string::npos || name.find("_skeleton") != std::string::npos) && ext == ".txt")
    return KinectDataset::msr3d;
  // a file renamed (joints_walk.txt, Joints_S01_E01.TXT) or never named so: its first line tells,
  // UTKinect's a frame number and 20 joints x 3 (61 numbers), MSR's one joint, x y z confidence
  // (4), MSRC-12's a time and 20 joints x 4 (81, in a .csv without commas)
  if (ext == ".txt") {
    const int n = first_line_numbers(path);
    if (n == 61) return KinectDataset::utkinect;
    if (n == 4) return KinectDataset::msr3d;
  }
  if (ext == ".csv" && first_line_numbers(path) == 81) return KinectDataset::msrc12;
  return std::nullopt;
}

core::Result<anim::BodyStream> kinect_dataset_load(const std::filesystem::path& path, KinectDataset dataset) {
  switch (dataset) {
    case KinectDataset::utkinect: return utkinect_load(path);
    case KinectDataset::msr3d: return msr3d_load(path);
    case KinectDataset::msrc12: break;
  }
  return msrc12_load(path);
}

core::Result<anim::BodyStream> skeleton_recording_load(const std::filesystem::path& path) {
  std::error_code ec;
  // a folder or a missing file: body_stream_load's message names it
  if (std::filesystem::is_regular_file(path, ec))
    if (const auto ds = kinect_dataset_detect(path)) return kinect_dataset_load(path, *ds);
  return body_stream_load(path);
}

}  // namespace engine::assets
