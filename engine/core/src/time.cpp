#include <engine/core/time.hpp>

#include <algorithm>

namespace engine::core {

FrameClock FrameClock::real_time(double max_dt_s) {
  FrameClock clock;
  clock.max_dt_s_ = max_dt_s;
  return clock;
}

FrameClock FrameClock::fixed_step(double dt_s) {
  FrameClock clock;
  clock.fixed_dt_s_ = dt_s > 0.0 ? dt_s : 1.0 / 60.0;
  return clock;
}

FrameTime FrameClock::tick() {
  double dt = 0.0;
  if (is_fixed()) {
    dt = fixed_dt_s_;
  } else {
    auto now = std::chrono::steady_clock::now();
    if (started_) dt = std::clamp(std::chrono::duration<double>(now - last_).count(), 0.0, max_dt_s_);
    last_ = now;
  }
  if (started_) {
    current_.frame += 1;
    current_.time_s += dt;
  }
  current_.dt_s = started_ || is_fixed() ? dt : 0.0;
  started_ = true;
  return current_;
}

double monotonic_seconds() {
  using clock = std::chrono::steady_clock;
  static const auto start = clock::now();
  return std::chrono::duration<double>(clock::now() - start).count();
}

}  // namespace engine::core
