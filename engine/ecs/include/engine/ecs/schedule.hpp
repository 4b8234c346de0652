#pragma once
// The frame schedule: named phases run in order, systems inside a phase in the order added.
// The app owns the schedule (the engine does not control the main loop). Default phases, the
// engine's generic ones: input (devices and body sources polled), update (gameplay logic),
// animation (poses), render (drawing). A module adds its own phases and systems through its
// install call (motion_search adds capture and search after input; engine::scene adds frame
// before render and present after it), so the defaults name nothing a module owns.

#include <engine/core/result.hpp>
#include <engine/core/time.hpp>

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace engine::ecs {

class Registry;

/// A system is a plain function of the world and the frame time.
using System = std::function<void(Registry&, const core::FrameTime&)>;

class Schedule {
 public:
  /// Phases input, update, animation, render.
  Schedule();
  /// A schedule with the given phases, in order.
  explicit Schedule(std::vector<std::string> phases);

  /// Inserts a phase right after `after` (or first when `after` is empty).
  core::Status add_phase(std::string name, std::string_view after);
  /// Inserts `name` right after `after` unless it exists already (then checks it comes after
  /// `after`); what a module's install calls so that installing twice, or two modules sharing a
  /// phase, is no error.
  core::Status ensure_phase(std::string name, std::string_view after);
  /// Appends a system to a phase; names must be unique within the schedule.
  core::Status add_system(std::string_view phase, std::string name, System system);
  bool remove_system(std::string_view name);
  bool has_phase(std::string_view name) const;
  bool has_system(std::string_view name) const;

  /// Runs every system once, phase by phase.
  void run(Registry& registry, const core::FrameTime& time);

  std::vector<std::string> phases() const;
  /// "phase/system" in execution order.
  std::vector<std::string> order() const;
  /// Seconds each system took in the last run, in execution order.
  std::vector<std::pair<std::string, double>> last_timings() const;

 private:
  struct Entry {
    std::string name;
    System fn;
    double last_s = 0.0;
  };
  struct Phase {
    std::string name;
    std::vector<Entry> systems;
  };
  std::vector<Phase> phases_;
};

}  // namespace engine::ecs
