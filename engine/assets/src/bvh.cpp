#include <engine/anim/euler.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/assets/limits.hpp>
#include <engine/assets/text.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>

#include "text_scan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <functional>
#include <cmath>
#include <unordered_set>
#include <vector>

namespace engine::assets {
namespace {

using detail::parse_number;
using detail::Scanner;
using detail::Token;

enum class Channel { xpos, ypos, zpos, xrot, yrot, zrot };

struct JointDef {
  std::string name;
  int parent = -1;
  glm::vec3 offset{0.0f};
  std::vector<Channel> channels;
  std::optional<glm::vec3> end_site;
};

std::optional<Channel> parse_channel(std::string_view s) {
  std::string l;
  for (char c : s) l += char(std::tolower(static_cast<unsigned char>(c)));
  if (l == "xposition") return Channel::xpos;
  if (l == "yposition") return Channel::ypos;
  if (l == "zposition") return Channel::zpos;
  if (l == "xrotation") return Channel::xrot;
  if (l == "yrotation") return Channel::yrot;
  if (l == "zrotation") return Channel::zrot;
  return std::nullopt;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& file) : scan_(text), file_(file) {}

  template <typename... Args>
  core::Unexpected error(int line, fmt::format_string<Args...> f, Args&&... args) {
    return core::fail(core::ErrorCode::parse_error, "{}:{}: {}", file_, line, fmt::format(f, std::forward<Args>(args)...));
  }

  core::Result<float> number(const char* what) {
    Token t = scan_.next();
    if (t.text.empty()) return error(t.line, "unexpected end of file, expected {}", what);
    auto v = parse_number<float>(t.text);
    if (!v) return error(t.line, "expected {} (a finite number), found '{}'", what, excerpt(t.text));
    return *v;
  }

  core::Result<glm::vec3> offset() {
    Token t = scan_.next();
    if (t.text != "OFFSET") return error(t.line, "expected OFFSET, found '{}'", excerpt(t.text));
    glm::vec3 v(0.0f);
    for (int k = 0; k < 3; ++k) {
      auto x = number("an OFFSET value");
      if (!x) return core::unexpected(x.error());
      v[k] = *x;
    }
    return v;
  }

  // After a ROOT/JOINT name: '{' OFFSET [CHANNELS n ...]. The joint's children and its closing
  // '}' are read by `hierarchy`.
  core::Status joint_open(int index) {
    JointDef& joint = joints_[std::size_t(index)];
    Token t = scan_.next();
    if (t.text != "{") return error(t.line, "expected '{{' after joint '{}', found '{}'", excerpt(joint.name), excerpt(t.text));
    auto off = offset();
    if (!off) return core::unexpected(off.error());
    joint.offset = *off;
    if (scan_.peek().text == "CHANNELS") {
      scan_.next();
      Token nt = scan_.next();
      auto n = parse_number<int>(nt.text);
      if (!n || *n < 0 || *n > 6) return error(nt.line, "CHANNELS count must be 0..6, found '{}'", excerpt(nt.text));
      for (int k = 0; k < *n; ++k) {
        Token c = scan_.next();
        auto ch = parse_channel(c.text);
        if (!ch) return error(c.line, "unknown channel '{}' in joint '{}'", excerpt(c.text), excerpt(joint.name));
        if (std::find(joint.channels.begin(), joint.channels.end(), *ch) != joint.channels.end())
          return error(c.line, "channel '{}' appears twice in joint '{}'", excerpt(c.text), excerpt(joint.name));
        joint.channels.push_back(*ch);
      }
    }
    return {};
  }

  // One ROOT's hierarchy, read with an explicit stack of open joints (not recursion), so a file
  // nesting joints a million deep is an error at kMaxJointDepth, not a stack overflow.
  core::Status hierarchy(int root) {
    ENGINE_TRY_STATUS(joint_open(root));
    std::vector<int> open{root};
    while (!open.empty()) {
      const int index = open.back();
      Token t = scan_.next();
      if (t.text == "}") {
        open.pop_back();
      } else if (t.text == "JOINT") {
        if (open.size() >= kMaxJointDepth)
          return error(t.line, "joints nested more than {} deep (in joint '{}')", kMaxJointDepth,
                       excerpt(joints_[std::size_t(index)].name));
        auto child = new_joint(index);
        if (!child) return core::unexpected(child.error());
        ENGINE_TRY_STATUS(joint_open(*child));
        open.push_back(*child);
      } else if (t.text == "End") {
        Token site = scan_.next();
        if (site.text != "Site") return error(site.line, "expected 'End Site', found 'End {}'", excerpt(site.text));
        Token brace = scan_.next();
        if (brace.text != "{") return error(brace.line, "expected '{{' after End Site, found '{}'", excerpt(brace.text));
        auto eo = offset();
        if (!eo) return core::unexpected(eo.error());
        Token close = scan_.next();
        if (close.text != "}") return error(close.line, "expected '}}' to close End Site, found '{}'", excerpt(close.text));
        joints_[std::size_t(index)].end_site = *eo;
      } else if (t.text.empty()) {
        return error(t.line, "unexpected end of file inside joint '{}'", excerpt(joints_[std::size_t(index)].name));
      } else {
        return error(t.line, "expected JOINT, End Site or '}}' in joint '{}', found '{}'", excerpt(joints_[std::size_t(index)].name),
                     excerpt(t.text));
      }
    }
    return {};
  }

  core::Result<int> new_joint(int parent) {
    std::string_view raw = scan_.rest_of_line();
    if (raw.empty()) return error(scan_.line(), "joint without a name");
    if (joints_.size() >= kMaxJoints) return error(scan_.line(), "more than {} joints", kMaxJoints);
    JointDef j;
    j.name = name_sanitize(raw);
    j.parent = parent;
    if (!names_.insert(j.name).second) return error(scan_.line(), "duplicate joint name '{}'", excerpt(j.name));
    joints_.push_back(std::move(j));
    return int(joints_.size() - 1);
  }

  core::Result<anim::Clip> parse(const BvhOptions& options, BvhInfo* info) {
    Token t = scan_.next();
    if (t.text != "HIERARCHY") return error(t.line, "not a BVH file: expected HIERARCHY, found '{}'", excerpt(t.text));
    t = scan_.next();
    while (t.text == "ROOT") {
      auto root = new_joint(-1);
      if (!root) return core::unexpected(root.error());
      ENGINE_TRY_STATUS(hierarchy(*root));
      t = scan_.next();
    }
    if (joints_.empty()) return error(t.line, "expected ROOT, found '{}'", excerpt(t.text));
    if (t.text != "MOTION") return error(t.line, "expected MOTION after the hierarchy, found '{}'", excerpt(t.text));
    t = scan_.next();
    if (t.text != "Frames:") return error(t.line, "expected 'Frames:', found '{}'", excerpt(t.text));
    Token fn = scan_.next();
    if (fn.line != t.line) return error(t.line, "'Frames:' without a frame count on its line");
    auto frames = parse_number<long>(fn.text);
    if (!frames && !fn.text.empty() && std::all_of(fn.text.begin(), fn.text.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return error(fn.line, "Frames {} is more than any file can hold", excerpt(fn.text));
    if (!frames || *frames < 0) return error(fn.line, "Frames must be a non-negative integer, found '{}'", excerpt(fn.text));
    Token a = scan_.next(), b = scan_.next();
    if (a.text != "Frame" || b.text != "Time:")
      return error(a.line, "expected 'Frame Time:', found '{} {}'", excerpt(a.text), excerpt(b.text));
    Token ft = scan_.next();
    if (ft.line != b.line) return error(b.line, "'Frame Time:' without a value on its line");
    auto frame_time = parse_number<double>(ft.text);
    if (!frame_time || *frame_time <= 0.0)
      return error(ft.line, "Frame Time must be a positive number, found '{}'", excerpt(ft.text));
    if (*frame_time < 1.0 / kMaxFrameRate || *frame_time > 1.0 / kMinFrameRate)
      return error(ft.line, "Frame Time {} s is outside [{}, {}] s", *frame_time, 1.0 / kMaxFrameRate, 1.0 / kMinFrameRate);
    if (*frames == 0) return error(fn.line, "the file has no frames");

    std::size_t nch = 0;
    for (const auto& j : joints_) nch += j.channels.size();
    if (nch == 0) return error(fn.line, "no joint has CHANNELS, so the frames hold nothing");
    // Sizes from the file, checked before allocating: each value takes at least two bytes (a digit
    // and a separator), and the clip's pose data is frames x joints.
    const std::size_t can_hold = scan_.remaining().size() / (2 * nch);
    if (std::size_t(*frames) > can_hold)
      return error(fn.line, "truncated: Frames says {} but the rest of the file can hold at most {} frames of {} values",
                   *frames, can_hold, nch);
    if (std::size_t(*frames) > kMaxClipJointFrames / joints_.size())
      return error(fn.line, "{} frames of {} joints is more than the {} joint-frames a clip may have", *frames,
                   joints_.size(), kMaxClipJointFrames);
    // Motion: one line per frame with exactly nch numbers.
    scan_.next_line();
    std::vector<float> values;
    values.reserve(std::size_t(*frames) * nch);
    long frame = 0;
    while (frame < *frames) {
      std::string_view line = scan_.rest_of_line();
      int line_no = scan_.line();
      if (scan_.eof() && line.empty())
        return error(line_no, "truncated: Frames says {} but the file ends after {} frames", *frames, frame);
      scan_.next_line();
      if (line.empty()) continue;
      std::size_t count = 0;
      std::size_t p = 0;
      while (p < line.size()) {
        while (p < line.size() && (line[p] == ' ' || line[p] == '\t')) ++p;
        if (p >= line.size()) break;
        std::size_t q = p;
        while (q < line.size() && line[q] != ' ' && line[q] != '\t') ++q;
        auto v = parse_number<float>(line.substr(p, q - p));
        if (!v)
          return error(line_no, "frame {}: value {} is not a finite number: '{}'", frame, count + 1,
                       excerpt(line.substr(p, q - p)));
        if (count < nch) values.push_back(*v);
        ++count;
        p = q;
      }
      if (count != nch) return error(line_no, "frame {}: expected {} channel values, found {}", frame, nch, count);
      ++frame;
    }
    if (!scan_.at_end()) core::log_warn("{}: data after the declared {} frames ignored", file_, *frames);

    double scale = 1.0;
    anim::SkeletonDesc desc;
    for (const auto& j : joints_) {
      desc.names.push_back(j.name);
      desc.parents.push_back(j.parent);
      desc.offsets.push_back(j.offset);
      desc.end_sites.push_back(j.end_site);
    }
    // every OFFSET (and End Site) zero: a skeleton of no size, whose units cannot be told and whose
    // body cannot be measured or mapped (it would give a 0 m performer or NaN joints downstream)
    if (!(diameter(desc) > 0.0))
      return core::fail(core::ErrorCode::parse_error, "{}: every joint's OFFSET is zero: the skeleton has no size", file_);
    if (options.metres_per_unit) {
      scale = *options.metres_per_unit;
    } else {
      scale = bvh_detect_metres_per_unit(diameter(desc));
    }
    for (auto& o : desc.offsets) o *= float(scale);
    for (auto& e : desc.end_sites)
      if (e) *e *= float(scale);
    auto skeleton = anim::Skeleton::create(std::move(desc));
    if (!skeleton) return core::fail(core::ErrorCode::parse_error, "{}: {}", file_, excerpt(skeleton.error().message, 300));  // it quotes joint names

    anim::Clip clip;
    clip.name = std::filesystem::path(file_).stem().string();
    clip.skeleton = std::move(*skeleton);
    clip.fps = options.fps ? *options.fps : 1.0 / *frame_time;
    const std::size_t nj = joints_.size();
    clip.resize(std::size_t(*frames));
    std::size_t c = 0;
    for (std::size_t f = 0; f < std::size_t(*frames); ++f) {
      const float* row = values.data() + f * nch;
      c = 0;
      for (std::size_t j = 0; j < nj; ++j) {
        glm::vec3 pos = clip.skeleton.offsets()[j];
        std::array<char, 3> axes{};
        glm::vec3 deg(0.0f);
        int nrot = 0;
        bool has_pos = false;
        glm::vec3 p(0.0f);
        for (Channel ch : joints_[j].channels) {
          float v = row[c++];
          switch (ch) {
            case Channel::xpos: p.x = v, has_pos = true; break;
            case Channel::ypos: p.y = v, has_pos = true; break;
            case Channel::zpos: p.z = v, has_pos = true; break;
            case Channel::xrot: if (nrot < 3) axes[std::size_t(nrot)] = 'X', deg[nrot] = v; ++nrot; break;
            case Channel::yrot: if (nrot < 3) axes[std::size_t(nrot)] = 'Y', deg[nrot] = v; ++nrot; break;
            case Channel::zrot: if (nrot < 3) axes[std::size_t(nrot)] = 'Z', deg[nrot] = v; ++nrot; break;
          }
        }
        if (has_pos) pos = p * float(scale);
        glm::quat q(1, 0, 0, 0);
        if (nrot == 3) {
          q = anim::euler_to_quat(axes, deg);
        } else {
          for (int k = 0; k < nrot && k < 3; ++k) {
            glm::vec3 axis(axes[std::size_t(k)] == 'X', axes[std::size_t(k)] == 'Y', axes[std::size_t(k)] == 'Z');
            q = q * glm::angleAxis(glm::radians(deg[k]), axis);
          }
        }
        clip.local_positions(f, j) = pos;
        clip.local_rotations(f, j) = q;
      }
    }
    // an explicit skip must leave a frame (clamping it left one, silently, of a clip cut to nothing)
    if (options.skip_leading_frames >= 0 && std::size_t(options.skip_leading_frames) >= clip.frames())
      return core::fail(core::ErrorCode::invalid_argument, "{}: skipping {} leading frames leaves none of its {}", file_,
                        options.skip_leading_frames, clip.frames());
    std::size_t skip = leading_frames_to_skip(clip, options.skip_leading_frames);
    if (skip > 0) clip = anim::clip_slice(clip, skip, clip.frames() - skip);
    if (info) {
      info->metres_per_unit = scale;
      info->skipped_frames = skip;
      info->channels = nch;
      info->file_frame_time = *frame_time;
    }
    return clip;
  }

  // Longest tip-to-tip path through the hierarchy, summing offset lengths (end sites included).
  static double diameter(const anim::SkeletonDesc& d) {
    const std::size_t n = d.names.size();
    // top1/top2: the two longest downward paths from a joint through different children.
    double best = 0.0;
    std::vector<double> top1(n, 0.0), top2(n, 0.0);
    for (std::size_t i = n; i-- > 0;) {
      if (d.end_sites[i]) {
        double e = glm::length(*d.end_sites[i]);
        if (e > top1[i]) top2[i] = top1[i], top1[i] = e;
        else if (e > top2[i]) top2[i] = e;
      }
      best = std::max(best, top1[i] + top2[i]);
      int p = d.parents[i];
      if (p >= 0) {
        double via = top1[i] + glm::length(d.offsets[i]);
        auto pi = std::size_t(p);
        if (via > top1[pi]) top2[pi] = top1[pi], top1[pi] = via;
        else if (via > top2[pi]) top2[pi] = via;
      }
    }
    return best;
  }

  // cgspeed files start with a synthetic T-pose and DAZ files blend in from a rest pose: frames
  // whose step to the next frame is far larger than the clip's typical step are not motion.
  std::size_t leading_frames_to_skip(const anim::Clip& clip, int requested) {
    if (requested >= 0) return std::min<std::size_t>(std::size_t(requested), clip.frames() > 0 ? clip.frames() - 1 : 0);
    const std::size_t n = clip.frames();
    if (n < 8) return 0;
    auto step = [&](std::size_t f) {
      double worst = 0.0;
      for (std::size_t j = 0; j < clip.skeleton.size(); ++j) {
        double d = std::abs(double(glm::dot(clip.local_rotations(f, j), clip.local_rotations(f + 1, j))));
        worst = std::max(worst, 2.0 * std::acos(std::min(1.0, d)));
      }
      return glm::degrees(worst);
    };
    std::vector<double> steps;
    for (std::size_t f = 0; f + 1 < n; ++f) steps.push_back(step(f));
    std::vector<double> sorted = steps;
    std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
    double median = sorted[sorted.size() / 2];
    double threshold = std::max(20.0, 8.0 * median);
    std::size_t skip = 0;
    const std::size_t limit = std::min<std::size_t>(10, n / 4);
    while (skip < limit && steps[skip] > threshold) ++skip;
    return skip;
  }

 private:
  Scanner scan_;
  std::string file_;
  std::vector<JointDef> joints_;
  std::unordered_set<std::string> names_;
};

}  // namespace

double bvh_detect_metres_per_unit(double diameter) {
  if (!(diameter > 0.0)) return 1.0;
  const double candidates[] = {1.0, 0.01, 0.001, 0.0254 / 0.45};
  double best = 1.0, best_err = 1e30;
  for (double c : candidates) {
    double err = std::abs(std::log(diameter * c / 2.0));
    if (err < best_err) best_err = err, best = c;
  }
  return best;
}

core::Result<anim::Clip> bvh_parse(std::string_view text, const std::string& file_name, const BvhOptions& options,
                                   BvhInfo* info) {
  text = core::without_bom(text);
  if (options.fps && !(*options.fps >= kMinFrameRate && *options.fps <= kMaxFrameRate))
    return core::fail(core::ErrorCode::invalid_argument, "{}: fps override {} is outside [{}, {}]", file_name, *options.fps,
                      kMinFrameRate, kMaxFrameRate);
  if (options.metres_per_unit && !(*options.metres_per_unit > 0.0 && std::isfinite(*options.metres_per_unit)))
    return core::fail(core::ErrorCode::invalid_argument, "{}: unit scale must be positive", file_name);
  Parser parser(text, file_name);
  return parser.parse(options, info);
}

core::Result<anim::Clip> bvh_load(const std::filesystem::path& path, const BvhOptions& options, BvhInfo* info) {
  auto text = core::read_file(path);
  if (!text) return core::unexpected(text.error());
  return bvh_parse(*text, path.string(), options, info);
}

std::string bvh_write(const anim::Clip& clip, double units_per_metre) {
  const auto& s = clip.skeleton;
  const std::size_t n = s.size();
  const float k = float(units_per_metre);
  std::vector<bool> six(n, false);
  for (std::size_t j = 0; j < n; ++j) {
    if (s.parent(j) < 0) {
      six[j] = true;
      continue;
    }
    for (std::size_t f = 0; f < clip.frames() && !six[j]; ++f)
      if (glm::length(clip.local_positions(f, j) - s.offsets()[j]) > 1e-6f) six[j] = true;
  }
  fmt::memory_buffer out;
  auto indent = [&](int depth) {
    for (int i = 0; i < depth; ++i) out.push_back('\t');
  };
  std::vector<int> depth(n, 0);
  fmt::format_to(std::back_inserter(out), "HIERARCHY\n");
  // Joints are stored parent-before-child in DFS order as read; write them by walking children.
  std::function<void(std::size_t, int)> write_joint = [&](std::size_t j, int d) {
    indent(d);
    fmt::format_to(std::back_inserter(out), "{} {}\n", s.parent(j) < 0 ? "ROOT" : "JOINT", s.name(j));
    indent(d);
    out.push_back('{');
    out.push_back('\n');
    glm::vec3 o = s.offsets()[j] * k;
    indent(d + 1);
    fmt::format_to(std::back_inserter(out), "OFFSET {:.6f} {:.6f} {:.6f}\n", o.x, o.y, o.z);
    indent(d + 1);
    if (six[j]) fmt::format_to(std::back_inserter(out), "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n");
    else fmt::format_to(std::back_inserter(out), "CHANNELS 3 Zrotation Yrotation Xrotation\n");
    for (int c : s.children(j)) write_joint(std::size_t(c), d + 1);
    if (const auto& e = s.end_site(j)) {
      glm::vec3 eo = *e * k;
      indent(d + 1);
      fmt::format_to(std::back_inserter(out), "End Site\n");
      indent(d + 1);
      fmt::format_to(std::back_inserter(out), "{{\n");
      indent(d + 2);
      fmt::format_to(std::back_inserter(out), "OFFSET {:.6f} {:.6f} {:.6f}\n", eo.x, eo.y, eo.z);
      indent(d + 1);
      fmt::format_to(std::back_inserter(out), "}}\n");
    }
    indent(d);
    fmt::format_to(std::back_inserter(out), "}}\n");
  };
  // The writer's DFS order must equal index order for the channel layout to match on re-read.
  std::vector<std::size_t> order;
  std::function<void(std::size_t)> collect = [&](std::size_t j) {
    order.push_back(j);
    for (int c : s.children(j)) collect(std::size_t(c));
  };
  for (std::size_t j = 0; j < n; ++j)
    if (s.parent(j) < 0) {
      collect(j);
      write_joint(j, 0);
    }
  fmt::format_to(std::back_inserter(out), "MOTION\nFrames: {}\nFrame Time: {:.9f}\n", clip.frames(), 1.0 / clip.fps);
  const std::array<char, 3> zyx{'Z', 'Y', 'X'};
  for (std::size_t f = 0; f < clip.frames(); ++f) {
    bool first = true;
    auto put = [&](float v) {
      if (!first) out.push_back(' ');
      first = false;
      fmt::format_to(std::back_inserter(out), "{:.4f}", std::abs(v) < 5e-5f ? 0.0f : v);
    };
    for (std::size_t j : order) {
      if (six[j]) {
        glm::vec3 p = clip.local_positions(f, j) * k;
        put(p.x), put(p.y), put(p.z);
      }
      glm::vec3 e = anim::quat_to_euler(zyx, clip.local_rotations(f, j));
      put(e.x), put(e.y), put(e.z);
    }
    out.push_back('\n');
  }
  return fmt::to_string(out);
}

core::Status bvh_save(const std::filesystem::path& path, const anim::Clip& clip, double units_per_metre) {
  return core::write_file_atomic(path, bvh_write(clip, units_per_metre));
}

}  // namespace engine::assets
