#include <engine/input/body_source.hpp>

namespace engine::input {

RecordedSource::RecordedSource(anim::BodyStream stream, bool loop, std::string name, double start_s)
    : stream_(std::move(stream)), loop_(loop), name_(std::move(name)), cycle_offset_(start_s) {
  if (stream_.frames.size() > 1) {
    const auto& f = stream_.frames;
    double dt = (f.back().time_s - f.front().time_s) / double(f.size() - 1);
    period_ = f.back().time_s - f.front().time_s + dt;  // a loop restarts one frame period after the last frame
  }
}

core::Result<std::size_t> RecordedSource::poll(double now_s, std::vector<anim::BodyFrame>& out) {
  const auto& f = stream_.frames;
  if (f.empty()) return std::size_t(0);
  const double t0 = f.front().time_s;
  std::size_t n = 0;
  for (;;) {
    if (next_ >= f.size()) {
      if (!loop_ || period_ <= 0.0) break;
      next_ = 0;
      cycle_offset_ += period_;
    }
    double due = f[next_].time_s - t0 + cycle_offset_;
    if (due > now_s + 1e-9) break;
    anim::BodyFrame frame = f[next_];
    frame.time_s = due;
    out.push_back(frame);
    ++next_;
    ++n;
  }
  return n;
}

core::Result<std::unique_ptr<SimulatedSource>> SimulatedSource::create(const anim::Clip& clip, const anim::KinectSimOptions& options,
                                                                       bool loop) {
  auto mapping = anim::body_map_auto(clip.skeleton);
  if (!mapping) return core::unexpected(mapping.error());
  auto stream = anim::kinect_simulate(clip, *mapping, options);
  if (stream.frames.empty()) return core::fail(core::ErrorCode::invalid_argument, "{}: the clip has no frames", clip.name);
  return std::unique_ptr<SimulatedSource>(new SimulatedSource(RecordedSource(std::move(stream), loop, clip.name)));
}

}  // namespace engine::input
