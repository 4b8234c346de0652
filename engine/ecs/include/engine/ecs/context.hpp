#pragma once
// Per-world resources looked up by type (EnTT's ctx()): the frame time, the input frame, an
// asset cache, a renderer handle. There are no global singletons; each Registry owns one.

#include <engine/core/assert.hpp>
#include <engine/ecs/type_id.hpp>

#include <memory>
#include <utility>
#include <vector>

namespace engine::ecs {

class Context {
 public:
  /// Creates (or replaces) the resource of type T.
  template <typename T, typename... Args>
  T& emplace(Args&&... args) {
    auto& slot = slot_for<T>();
    slot = Holder(new T(std::forward<Args>(args)...), [](void* p) { delete static_cast<T*>(p); });
    return *static_cast<T*>(slot.get());
  }
  /// The resource of type T, or nullptr.
  template <typename T>
  T* find() {
    std::size_t id = detail::type_id<T>();
    return id < slots_.size() ? static_cast<T*>(slots_[id].get()) : nullptr;
  }
  template <typename T>
  const T* find() const {
    std::size_t id = detail::type_id<T>();
    return id < slots_.size() ? static_cast<const T*>(slots_[id].get()) : nullptr;
  }
  /// The resource of type T; it must exist.
  template <typename T>
  T& get() {
    T* p = find<T>();
    ENGINE_ASSERT(p != nullptr, "Context::get: resource not present");
    return *p;
  }
  template <typename T>
  bool contains() const { return find<T>() != nullptr; }
  template <typename T>
  bool erase() {
    std::size_t id = detail::type_id<T>();
    if (id >= slots_.size() || !slots_[id]) return false;
    slots_[id].reset();
    return true;
  }

 private:
  using Holder = std::unique_ptr<void, void (*)(void*)>;
  template <typename T>
  Holder& slot_for() {
    std::size_t id = detail::type_id<T>();
    while (slots_.size() <= id) slots_.emplace_back(nullptr, [](void*) {});
    return slots_[id];
  }
  std::vector<Holder> slots_;
};

}  // namespace engine::ecs
