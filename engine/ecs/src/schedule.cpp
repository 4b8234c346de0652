#include <engine/ecs/registry.hpp>
#include <engine/ecs/schedule.hpp>

#include <algorithm>
#include <chrono>

namespace engine::ecs {

Schedule::Schedule() : Schedule({"input", "update", "animation", "render"}) {}

Schedule::Schedule(std::vector<std::string> phases) {
  for (auto& name : phases) phases_.push_back(Phase{std::move(name), {}});
}

core::Status Schedule::add_phase(std::string name, std::string_view after) {
  auto same = [&](const Phase& p) { return p.name == name; };
  if (std::any_of(phases_.begin(), phases_.end(), same))
    return core::fail(core::ErrorCode::invalid_argument, "schedule: phase '{}' already exists", name);
  auto pos = phases_.begin();
  if (!after.empty()) {
    pos = std::find_if(phases_.begin(), phases_.end(), [&](const Phase& p) { return p.name == after; });
    if (pos == phases_.end())
      return core::fail(core::ErrorCode::not_found, "schedule: no phase '{}' to insert '{}' after", after, name);
    ++pos;
  }
  phases_.insert(pos, Phase{std::move(name), {}});
  return {};
}

core::Status Schedule::ensure_phase(std::string name, std::string_view after) {
  auto index_of = [&](std::string_view n) {
    auto it = std::find_if(phases_.begin(), phases_.end(), [&](const Phase& p) { return p.name == n; });
    return it == phases_.end() ? -1 : int(it - phases_.begin());
  };
  const int have = index_of(name);
  if (have < 0) return add_phase(std::move(name), after);
  if (after.empty()) return {};
  const int before = index_of(after);
  if (before < 0) return core::fail(core::ErrorCode::not_found, "schedule: no phase '{}' for '{}' to follow", after, name);
  if (before >= have)
    return core::fail(core::ErrorCode::invalid_argument, "schedule: phase '{}' exists but runs before '{}'", name, after);
  return {};
}

bool Schedule::has_phase(std::string_view name) const {
  return std::any_of(phases_.begin(), phases_.end(), [&](const Phase& p) { return p.name == name; });
}

bool Schedule::has_system(std::string_view name) const {
  for (const auto& p : phases_)
    for (const auto& s : p.systems)
      if (s.name == name) return true;
  return false;
}

core::Status Schedule::add_system(std::string_view phase, std::string name, System system) {
  if (!system) return core::fail(core::ErrorCode::invalid_argument, "schedule: system '{}' is empty", name);
  for (const auto& p : phases_)
    for (const auto& s : p.systems)
      if (s.name == name)
        return core::fail(core::ErrorCode::invalid_argument, "schedule: system '{}' already added to phase '{}'",
                          name, p.name);
  for (auto& p : phases_) {
    if (p.name == phase) {
      p.systems.push_back(Entry{std::move(name), std::move(system)});
      return {};
    }
  }
  return core::fail(core::ErrorCode::not_found, "schedule: no phase '{}' for system '{}'", phase, name);
}

bool Schedule::remove_system(std::string_view name) {
  for (auto& p : phases_) {
    auto it = std::find_if(p.systems.begin(), p.systems.end(), [&](const Entry& e) { return e.name == name; });
    if (it != p.systems.end()) {
      p.systems.erase(it);
      return true;
    }
  }
  return false;
}

void Schedule::run(Registry& registry, const core::FrameTime& time) {
  using clock = std::chrono::steady_clock;
  for (auto& phase : phases_) {
    for (auto& system : phase.systems) {
      auto start = clock::now();
      system.fn(registry, time);
      system.last_s = std::chrono::duration<double>(clock::now() - start).count();
    }
  }
}

std::vector<std::string> Schedule::phases() const {
  std::vector<std::string> out;
  for (const auto& p : phases_) out.push_back(p.name);
  return out;
}

std::vector<std::string> Schedule::order() const {
  std::vector<std::string> out;
  for (const auto& p : phases_)
    for (const auto& s : p.systems) out.push_back(p.name + "/" + s.name);
  return out;
}

std::vector<std::pair<std::string, double>> Schedule::last_timings() const {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& p : phases_)
    for (const auto& s : p.systems) out.emplace_back(p.name + "/" + s.name, s.last_s);
  return out;
}

}  // namespace engine::ecs
