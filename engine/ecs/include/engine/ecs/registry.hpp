#pragma once
// The world: entities, one sparse-set storage per component type, per-world context resources
// and typed event queues. Components are plain aggregates; systems are plain functions that
// take the Registry and iterate views (see schedule.hpp).

#include <engine/core/assert.hpp>
#include <engine/ecs/context.hpp>
#include <engine/ecs/entity.hpp>
#include <engine/ecs/events.hpp>
#include <engine/ecs/storage.hpp>
#include <engine/ecs/type_id.hpp>
#include <engine/ecs/view.hpp>

#include <cstdint>
#include <memory>
#include <type_traits>
#include <vector>

namespace engine::ecs {

class Registry {
 public:
  Registry() = default;
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;
  Registry(Registry&&) = default;
  Registry& operator=(Registry&&) = default;

  Entity create();
  /// Removes every component of e and frees its slot; a dead or null handle is ignored.
  /// Returns whether e was alive.
  bool destroy(Entity e);
  bool alive(Entity e) const {
    return !e.is_null() && e.index < generations_.size() && generations_[e.index] == e.generation &&
           live_[e.index];
  }
  std::size_t alive_count() const { return alive_count_; }

  /// Adds (or replaces) component T on a live entity.
  template <typename T, typename... Args>
  T& emplace(Entity e, Args&&... args) {
    ENGINE_ASSERT(alive(e), "Registry::emplace on a dead entity");
    return assure<T>().emplace(e, std::forward<Args>(args)...);
  }
  template <typename T>
  bool remove(Entity e) {
    auto* s = existing<T>();
    return s != nullptr && s->remove(e);
  }
  template <typename T>
  bool has(Entity e) const {
    auto* s = existing<T>();
    return s != nullptr && s->contains(e);
  }
  template <typename T>
  T* try_get(Entity e) {
    auto* s = existing<T>();
    return s ? s->find(e) : nullptr;
  }
  template <typename T>
  const T* try_get(Entity e) const {
    auto* s = existing<T>();
    return s ? s->find(e) : nullptr;
  }
  /// e must hold T.
  template <typename T>
  T& get(Entity e) {
    T* p = try_get<T>(e);
    ENGINE_ASSERT(p != nullptr, "Registry::get: entity lacks the component");
    return *p;
  }
  template <typename T>
  std::size_t count() const {
    auto* s = existing<T>();
    return s ? s->size() : 0;
  }

  /// View over entities with all of Ts; `const T` for read-only access.
  template <typename... Ts>
  View<Ts...> view() {
    return View<Ts...>(&assure<std::remove_const_t<Ts>>()...);
  }

  Context& ctx() { return context_; }
  const Context& ctx() const { return context_; }

  /// The world's queue for events of type E (created on first use).
  template <typename E>
  EventQueue<E>& events() {
    if (auto* q = context_.find<EventQueue<E>>()) return *q;
    return context_.emplace<EventQueue<E>>();
  }

 private:
  template <typename T>
  Storage<T>& assure() {
    static_assert(!std::is_const_v<T>);
    std::size_t id = detail::type_id<T>();
    if (id >= storages_.size()) storages_.resize(id + 1);
    if (!storages_[id]) storages_[id] = std::make_unique<Storage<T>>();
    return static_cast<Storage<T>&>(*storages_[id]);
  }
  template <typename T>
  Storage<T>* existing() const {
    std::size_t id = detail::type_id<T>();
    return id < storages_.size() ? static_cast<Storage<T>*>(storages_[id].get()) : nullptr;
  }

  std::vector<std::uint32_t> generations_;
  std::vector<bool> live_;
  std::vector<std::uint32_t> free_;
  std::size_t alive_count_ = 0;
  std::vector<std::unique_ptr<StorageBase>> storages_;
  Context context_;
};

}  // namespace engine::ecs
