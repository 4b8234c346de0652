#include <engine/input/depth_source.hpp>

#include <engine/core/assert.hpp>

namespace engine::input {

TrackedBodySource::TrackedBodySource(std::unique_ptr<DepthSource> depth, DepthTrackFn track, std::string name)
    : depth_(std::move(depth)), track_(std::move(track)), name_(std::move(name)) {
  ENGINE_ASSERT(depth_ && track_, "TrackedBodySource needs a depth source and a tracking function");
}

core::Result<std::size_t> TrackedBodySource::poll(double now_s, std::vector<anim::BodyFrame>& out) {
  pending_.clear();
  auto polled = depth_->poll(now_s, pending_);
  // frames that arrived before a failure are still tracked: they are real bodies, and the error
  // is reported after them (BodySource: an error means the sensor is gone)
  std::size_t n = 0;
  for (auto& frame : pending_) {
    auto body = track_(frame);
    if (!body) return core::fail(body.error().code, "{}: {}", depth_->describe(), body.error().message);
    ++depth_frames_;
    last_body_ = std::move(*body);
    if (last_body_) {
      last_body_->time_s = frame.time_s;
      out.push_back(*last_body_);
      ++bodies_;
      ++n;
    }
    last_ = std::move(frame);
    has_last_ = true;
  }
  pending_.clear();
  if (!polled) return core::unexpected(polled.error());
  return n;
}

std::string TrackedBodySource::describe() const { return name_ + " over " + depth_->describe(); }

RecordedDepthSource::RecordedDepthSource(std::vector<bodytrack::DepthFrame> frames, std::string name, double start_s)
    : frames_(std::move(frames)), name_(std::move(name)), start_s_(start_s) {}

core::Result<std::size_t> RecordedDepthSource::poll(double now_s, std::vector<bodytrack::DepthFrame>& out) {
  std::size_t n = 0;
  const double t0 = frames_.empty() ? 0.0 : frames_.front().time_s;
  while (next_ < frames_.size()) {
    const double due = start_s_ + (frames_[next_].time_s - t0);
    if (due > now_s) break;
    out.push_back(frames_[next_]);
    out.back().time_s = due;
    ++next_;
    ++n;
  }
  return n;
}

std::optional<BodyTracking> body_tracking_parse(std::string_view name) {
  if (name == "nite") return BodyTracking::nite;
  if (name == "depth") return BodyTracking::depth;
  if (name == "auto" || name == "automatic") return BodyTracking::automatic;
  return std::nullopt;
}

}  // namespace engine::input
