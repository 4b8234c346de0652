#include <motion_search/baselines.hpp>

#include <engine/anim/body_map.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace motion_search {
namespace {
std::vector<ClipScore> best_per_clip(const std::vector<double>& best, const std::vector<float>& offset, std::size_t n) {
  std::vector<ClipScore> out;
  for (std::size_t c = 0; c < n; ++c) out.push_back({std::uint32_t(c), -best[c], double(offset[c])});
  std::stable_sort(out.begin(), out.end(), [](const ClipScore& a, const ClipScore& b) { return a.score > b.score; });
  return out;
}
}  // namespace

std::vector<ClipScore> knn_rank(const MotionIndex& index, const QueryFeatures& q, bool all_samples) {
  const auto& x = index.samples;
  const std::size_t nf = x.cols(), n = x.rows();
  std::vector<double> mean(nf, 0), inv(nf, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t f = 0; f < nf; ++f) mean[f] += x(i, f);
  for (auto& m : mean) m /= double(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t f = 0; f < nf; ++f) inv[f] += (x(i, f) - mean[f]) * (x(i, f) - mean[f]);
  for (auto& v : inv) v = v > 0 ? 1.0 / std::sqrt(v / double(n)) : 0.0;
  std::vector<double> best(index.clips.size(), std::numeric_limits<double>::infinity());
  std::vector<float> offset(index.clips.size(), 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    if (!all_samples && index.sample_kind[i] != std::uint8_t(SampleKind::original)) continue;
    double d = 0;
    for (std::size_t f = 0; f < nf; ++f) {
      if (q.confidence[f] < 0.1f) continue;
      double z = (double(x(i, f)) - q.values[f]) * inv[f];
      d += z * z;
    }
    const auto& w = index.windows[index.sample_window[i]];
    if (d < best[w.clip]) best[w.clip] = d, offset[w.clip] = w.start_s;
  }
  return best_per_clip(best, offset, index.clips.size());
}

engine::core::Result<DtwDatabase> dtw_build(const MotionIndex& index, const std::vector<ClipSource>& sources) {
  DtwDatabase db;
  const double fps = index.settings.fps;
  std::vector<FrameFeatures> per_clip;
  for (const auto& s : sources) {
    auto clip = engine::anim::clip_resample(s.clip, fps);
    auto m = engine::anim::body_map_auto(clip.skeleton);
    if (!m) return engine::core::fail(m.error().code, "{}: {}", s.path, m.error().message);
    auto stream = engine::anim::clip_to_body_stream(clip, *m);
    per_clip.push_back(frame_features(stream.frames, stream_body_height(stream.frames).value_or(1.7)));
  }
  std::array<double, kPaperFrameFeatures> sum{}, sq{};
  double count = 0;
  for (const auto& ff : per_clip)
    for (std::size_t i = 0; i < ff.values.rows(); ++i, ++count)
      for (std::size_t k = 0; k < kPaperFrameFeatures; ++k) sum[k] += ff.values(i, k), sq[k] += ff.values(i, k) * ff.values(i, k);
  for (std::size_t k = 0; k < kPaperFrameFeatures; ++k) {
    db.mean[k] = float(sum[k] / count);
    double var = sq[k] / count - db.mean[k] * db.mean[k];
    db.inv_std[k] = var > 1e-12 ? float(1.0 / std::sqrt(var)) : 0.0f;
  }
  for (const auto& w : index.windows) {
    const auto& ff = per_clip[w.clip];
    auto first = std::size_t(std::lround(w.start_s * fps));
    auto len = std::size_t(std::lround(w.length_s * fps));
    len = std::min(len, ff.values.rows() - std::min(first, ff.values.rows()));
    engine::core::Array2D<float> seq((len + 1) / 2, kPaperFrameFeatures);
    for (std::size_t i = 0; i < seq.rows(); ++i)
      for (std::size_t k = 0; k < kPaperFrameFeatures; ++k)
        seq(i, k) = (ff.values(first + 2 * i, k) - db.mean[k]) * db.inv_std[k];
    db.sequences.push_back(std::move(seq));
    db.clip.push_back(w.clip);
    db.start_s.push_back(w.start_s);
  }
  return db;
}

std::vector<ClipScore> dtw_rank(const DtwDatabase& db, const FrameFeatures& query, std::size_t num_clips) {
  const std::size_t n = (query.values.rows() + 1) / 2;
  engine::core::Array2D<float> q(n, kPaperFrameFeatures);
  std::array<bool, kPaperFrameFeatures> use{};
  for (std::size_t k = 0; k < kPaperFrameFeatures; ++k) use[k] = true;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < kPaperFrameFeatures; ++k) {
      float v = query.values(2 * i, k);
      q(i, k) = std::isfinite(v) ? (v - db.mean[k]) * db.inv_std[k] : std::numeric_limits<float>::quiet_NaN();
    }
  std::vector<double> best(num_clips, std::numeric_limits<double>::infinity());
  std::vector<float> offset(num_clips, 0.0f);
  std::vector<double> prev, cur;
  for (std::size_t s = 0; s < db.sequences.size(); ++s) {
    const auto& r = db.sequences[s];
    const std::size_t m = r.rows();
    if (m == 0 || n == 0) continue;
    prev.assign(m + 1, std::numeric_limits<double>::infinity());
    cur.assign(m + 1, std::numeric_limits<double>::infinity());
    prev[0] = 0;
    for (std::size_t i = 1; i <= n; ++i) {
      cur[0] = std::numeric_limits<double>::infinity();
      for (std::size_t j = 1; j <= m; ++j) {
        double d = 0;
        for (std::size_t k = 0; k < kPaperFrameFeatures; ++k) {
          float a = q(i - 1, k);
          if (!std::isfinite(a)) continue;  // a missing joint's feature is left out
          double z = double(a) - r(j - 1, k);
          d += z * z;
        }
        cur[j] = std::sqrt(d) + std::min({prev[j], cur[j - 1], prev[j - 1]});
      }
      std::swap(prev, cur);
    }
    double cost = prev[m] / double(n + m);
    if (cost < best[db.clip[s]]) best[db.clip[s]] = cost, offset[db.clip[s]] = db.start_s[s];
  }
  return best_per_clip(best, offset, num_clips);
}

}  // namespace motion_search
