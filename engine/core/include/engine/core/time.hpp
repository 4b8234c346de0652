#pragma once
// Frame time: what every system receives each frame, and the clock that produces it.
// The clock runs either in real time (steady_clock) or stepped by a fixed dt, so tests,
// headless renders and recorded-input replays are deterministic.

#include <chrono>
#include <cstdint>

namespace engine::core {

struct FrameTime {
  double dt_s = 0.0;           ///< seconds since the previous frame
  double time_s = 0.0;         ///< seconds since the clock started
  std::uint64_t frame = 0;     ///< index of this frame, 0 for the first
};

class FrameClock {
 public:
  /// Real-time clock, dt measured with steady_clock and clamped to max_dt_s (debugger pauses).
  static FrameClock real_time(double max_dt_s = 0.25);
  /// Fixed-step clock: each tick advances exactly dt_s.
  static FrameClock fixed_step(double dt_s);

  /// Advances the clock and returns the new frame's time. The first tick has dt 0 in
  /// real-time mode and dt_s in fixed mode.
  FrameTime tick();
  const FrameTime& current() const { return current_; }
  bool is_fixed() const { return fixed_dt_s_ > 0.0; }

 private:
  FrameClock() = default;
  double fixed_dt_s_ = 0.0;
  double max_dt_s_ = 0.25;
  bool started_ = false;
  std::chrono::steady_clock::time_point last_{};
  FrameTime current_{};
};

/// Monotonic seconds, for measuring elapsed time in tools and benchmarks.
double monotonic_seconds();

}  // namespace engine::core
