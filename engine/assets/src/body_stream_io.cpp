#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/text.hpp>
#include <engine/core/fs.hpp>

#include "text_scan.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

namespace engine::assets {
namespace {

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') {
      std::string_view f = line.substr(start, i - start);
      while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
      while (!f.empty() && (f.back() == ' ' || f.back() == '\t' || f.back() == '\r')) f.remove_suffix(1);
      out.push_back(f);
      start = i + 1;
    }
  }
  return out;
}

}  // namespace

core::Result<anim::BodyStream> body_stream_parse(std::string_view text, const std::string& file) {
  text = core::without_bom(text);
  anim::BodyStream stream;
  std::vector<std::string_view> header;
  int time_col = -1, weight_col = -1;
  std::array<std::array<int, 4>, anim::kBodyJoints> cols{};
  detail::LineReader lines(text);
  std::string_view line;
  int line_no = 0;
  double last_time = -std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
#define BODY_STREAM_ERROR(...) \
  core::fail(core::ErrorCode::parse_error, "{}:{}: {}", file, line_no, fmt::format(__VA_ARGS__))
  while (lines.next(line, line_no)) {
    if (line.empty()) continue;
    if (line.front() == '#') {
      std::string_view body = line.substr(1);
      auto colon = body.find(':');
      if (colon != std::string_view::npos) {
        auto trim = [](std::string_view s) {
          while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
          while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
          return s;
        };
        auto key = trim(body.substr(0, colon));
        if (!key.empty() && key.find(' ') == std::string_view::npos)
          stream.meta.emplace_back(name_sanitize(key), name_sanitize(trim(body.substr(colon + 1))));
      }
      continue;
    }
    auto fields = split_commas(line);
    if (header.empty()) {
      header = fields;
      std::unordered_map<std::string_view, int> column_of, again;  // each name's first column, and its second
      for (std::size_t i = 0; i < header.size(); ++i)
        if (!column_of.emplace(header[i], int(i)).second) again.emplace(header[i], int(i));
      // a column's place (-1: none); a column this reader uses given twice is ambiguous (which one
      // is the joint?), columns it does not read may repeat
      auto column = [&](std::string_view name) -> core::Result<int> {
        auto it = column_of.find(name);
        if (it == column_of.end()) return -1;
        if (auto a = again.find(name); a != again.end())
          return BODY_STREAM_ERROR("column '{}' appears twice (columns {} and {})", excerpt(name), it->second + 1, a->second + 1);
        return it->second;
      };
      ENGINE_TRY(time_at, column("time"));
      ENGINE_TRY(weight_at, column("weight"));
      time_col = time_at, weight_col = weight_at;
      if (time_col < 0) return BODY_STREAM_ERROR("missing column 'time'");
      for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
        for (int k = 0; k < 4; ++k) {
          std::string name = fmt::format("{}_{}", anim::body_joint_name(j), "xyzc"[k]);
          ENGINE_TRY(at, column(name));
          if (at < 0) return BODY_STREAM_ERROR("missing column '{}'", name);
          cols[j][std::size_t(k)] = at;
        }
      }
      continue;
    }
    if (fields.size() != header.size())
      return BODY_STREAM_ERROR("expected {} fields, found {}", header.size(), fields.size());
    anim::BodyFrame frame;
    auto t = detail::parse_number<double>(fields[std::size_t(time_col)]);
    if (!t) return BODY_STREAM_ERROR("time '{}' is not a number", excerpt(fields[std::size_t(time_col)]));
    if (!(*t > last_time)) return BODY_STREAM_ERROR("time {} does not increase (previous {})", *t, last_time);
    last_time = *t;
    frame.time_s = *t;
    for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
      std::string_view cf = fields[std::size_t(cols[j][3])];
      auto c = detail::parse_number<float>(cf);
      if (!c) return BODY_STREAM_ERROR("{}_c '{}' is not a number", anim::body_joint_name(j), excerpt(cf));
      if (*c < 0.0f || *c > 1.0f) return BODY_STREAM_ERROR("{}_c {} is outside [0, 1]", anim::body_joint_name(j), *c);
      frame.confidence[j] = *c;
      for (int k = 0; k < 3; ++k) {
        std::string_view vf = fields[std::size_t(cols[j][std::size_t(k)])];
        if (*c == 0.0f) {  // missing joint: position ignored whatever it holds
          auto v = detail::parse_number<float>(vf);
          frame.positions[j][k] = v ? *v : float(nan);
          continue;
        }
        auto v = detail::parse_number<float>(vf);
        if (!v) return BODY_STREAM_ERROR("{}_{} '{}' is not a finite number", anim::body_joint_name(j), "xyz"[k], excerpt(vf));
        frame.positions[j][k] = *v;
      }
    }
    if (weight_col >= 0) {
      auto w = detail::parse_number<float>(fields[std::size_t(weight_col)]);
      if (!w) return BODY_STREAM_ERROR("weight '{}' is not a number", excerpt(fields[std::size_t(weight_col)]));
      if (*w < 0.0f || *w > 1.0f) return BODY_STREAM_ERROR("weight {} is outside [0, 1]", *w);
      frame.weight = *w;
    }
    stream.frames.push_back(frame);
  }
#undef BODY_STREAM_ERROR
  if (header.empty()) return core::fail(core::ErrorCode::parse_error, "{}: no header line (empty body stream)", file);
  return stream;
}

core::Result<anim::BodyStream> body_stream_load(const std::filesystem::path& path) {
  auto text = core::read_file(path);
  if (!text) return core::unexpected(text.error());
  return body_stream_parse(*text, path.string());
}

std::string body_stream_write(const anim::BodyStream& stream) {
  fmt::memory_buffer out;
  auto it = std::back_inserter(out);
  for (const auto& [k, v] : stream.meta) fmt::format_to(it, "# {}: {}\n", k, v);
  fmt::format_to(it, "time");
  for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
    auto n = anim::body_joint_name(j);
    fmt::format_to(it, ",{0}_x,{0}_y,{0}_z,{0}_c", n);
  }
  fmt::format_to(it, ",weight\n");
  for (const auto& f : stream.frames) {
    fmt::format_to(it, "{:.6f}", f.time_s);
    for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
      const auto& p = f.positions[j];
      if (f.confidence[j] == 0.0f || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        fmt::format_to(it, ",nan,nan,nan,0");
      else
        fmt::format_to(it, ",{:.5f},{:.5f},{:.5f},{:g}", p.x, p.y, p.z, f.confidence[j]);
    }
    fmt::format_to(it, ",{:g}\n", f.weight);
  }
  return fmt::to_string(out);
}

core::Status body_stream_save(const std::filesystem::path& path, const anim::BodyStream& stream) {
  return core::write_file_atomic(path, body_stream_write(stream));
}

}  // namespace engine::assets
