#pragma once
// Forward declarations for headers that only pass ECS types around.

namespace engine::ecs {
struct Entity;
class Registry;
class Schedule;
class Context;
template <typename E>
class EventQueue;
template <typename... Ts>
class View;
}  // namespace engine::ecs
