// engine_tour: the smallest complete engine loop. A world with a schedule of named phases,
// entities with components, a system that posts events and one that drains them, a fixed-step
// clock. Later samples (viewer, kinect_retrieval) grow from this shape.

#include <engine/core/log.hpp>
#include <engine/core/main_guard.hpp>
#include <engine/core/time.hpp>
#include <engine/ecs/registry.hpp>
#include <engine/ecs/schedule.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {
struct Position {
  float x = 0, y = 0;
};
struct Velocity {
  float x = 0, y = 0;
};
struct Name {
  std::string value;
};
struct LeftArena {
  engine::ecs::Entity who;
  double time_s;
};
constexpr float kArena = 5.0f;

void update_motion(engine::ecs::Registry& reg, const engine::core::FrameTime& t) {
  reg.view<Position, const Velocity>().each([&](engine::ecs::Entity e, Position& p, const Velocity& v) {
    p.x += v.x * float(t.dt_s);
    p.y += v.y * float(t.dt_s);
    if (std::abs(p.x) > kArena || std::abs(p.y) > kArena) reg.events<LeftArena>().post({e, t.time_s});
  });
}

void report_departures(engine::ecs::Registry& reg, const engine::core::FrameTime&) {
  reg.events<LeftArena>().drain([&](LeftArena& ev) {
    if (!reg.alive(ev.who)) return;
    const auto* name = reg.try_get<Name>(ev.who);
    std::printf("t=%5.2fs  %-8s left the arena\n", ev.time_s, name ? name->value.c_str() : "?");
    reg.destroy(ev.who);
  });
}
bool parse_frames(const char* text, int& frames) {
  char* end = nullptr;
  errno = 0;
  long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || errno == ERANGE || v < 0 || v > 1000000) return false;
  frames = int(v);
  return true;
}

int run(int argc, char** argv) {
  int frames = 300;
  if (argc > 2 || (argc == 2 && !parse_frames(argv[1], frames))) {
    std::fprintf(stderr, "usage: engine_tour [FRAMES]   (FRAMES: a whole number from 0 to 1000000, default 300)\n");
    return 2;
  }
  engine::ecs::Registry world;
  engine::ecs::Schedule schedule;
  if (auto s = schedule.add_system("animation", "motion", update_motion); !s) return 1;
  if (auto s = schedule.add_system("render", "report", report_departures); !s) return 1;

  const char* names[] = {"walker", "runner", "jumper", "crawler", "dancer"};
  for (int i = 0; i < 5; ++i) {
    auto e = world.create();
    world.emplace<Name>(e, names[i]);
    world.emplace<Position>(e);
    float angle = float(i) * 1.2566f;
    world.emplace<Velocity>(e, std::cos(angle) * float(i + 1), std::sin(angle) * float(i + 1));
  }
  auto clock = engine::core::FrameClock::fixed_step(1.0 / 60.0);
  for (int f = 0; f < frames && world.alive_count() > 0; ++f) schedule.run(world, clock.tick());
  std::printf("%zu entities still inside after %.2f s; schedule: ", world.alive_count(), clock.current().time_s);
  for (const auto& s : schedule.order()) std::printf("%s ", s.c_str());
  std::printf("\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return engine::core::guarded_main("engine_tour", [&] { return run(argc, argv); });
}
