#pragma once
// View over every entity that has all of Ts. `const A` in the list gives read-only access.
// Iteration walks the smallest storage and checks the others. During `each`, removing
// components or destroying entities (the current one or any other) is safe: removed entities
// are not visited afterwards, and entities or components added during the walk are not visited.
// References passed to the callback stay valid only until a component of the same type is added.

#include <engine/ecs/storage.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <tuple>
#include <type_traits>

namespace engine::ecs {

template <typename... Ts>
class View {
  static_assert(sizeof...(Ts) > 0, "a view needs at least one component type");

  template <typename T>
  using storage_of = Storage<std::remove_const_t<T>>;

 public:
  explicit View(storage_of<Ts>*... storages) : storages_(storages...) {}

  /// Calls fn(Entity, Ts&...) or fn(Ts&...) for each matching entity.
  template <typename Fn>
  void each(Fn&& fn) {
    LockGuard guard(*this);
    std::size_t driver = smallest();
    walk_driver(driver, fn, std::index_sequence_for<Ts...>{});
  }

  bool contains(Entity e) const { return (std::get<storage_of<Ts>*>(storages_)->contains(e) && ...); }

  /// e must be in the view.
  template <typename T>
  decltype(auto) get(Entity e) {
    static_assert((std::is_same_v<std::remove_const_t<T>, std::remove_const_t<Ts>> || ...), "type not in view");
    using Stored = std::remove_const_t<T>;
    using Listed = std::tuple_element_t<index_of<Stored>(), std::tuple<Ts...>>;
    Stored* p = std::get<Storage<Stored>*>(storages_)->find(e);
    ENGINE_ASSERT(p != nullptr, "View::get on an entity without the component");
    return static_cast<Listed&>(*p);
  }

  /// Upper bound on the number of matches (the smallest storage's size).
  std::size_t size_hint() const {
    std::size_t best = std::size_t(-1);
    ((best = std::min(best, std::get<storage_of<Ts>*>(storages_)->size())), ...);
    return best;
  }

  /// Number of matching entities (walks the view).
  std::size_t count() {
    std::size_t n = 0;
    each([&n](Entity, Ts&...) { ++n; });
    return n;
  }

 private:
  template <typename Stored>
  static constexpr std::size_t index_of() {
    std::size_t i = 0, found = 0;
    ((std::is_same_v<Stored, std::remove_const_t<Ts>> ? (found = i, ++i) : ++i), ...);
    return found;
  }

  struct LockGuard {
    explicit LockGuard(View& v) : view(v) { (std::get<storage_of<Ts>*>(view.storages_)->lock(), ...); }
    ~LockGuard() { (std::get<storage_of<Ts>*>(view.storages_)->unlock(), ...); }
    View& view;
  };

  std::size_t smallest() const {
    std::array<std::size_t, sizeof...(Ts)> sizes{std::get<storage_of<Ts>*>(storages_)->slot_count()...};
    std::size_t best = 0;
    for (std::size_t i = 1; i < sizes.size(); ++i)
      if (sizes[i] < sizes[best]) best = i;
    return best;
  }

  template <typename Fn, std::size_t... I>
  void walk_driver(std::size_t driver, Fn& fn, std::index_sequence<I...>) {
    // Dispatch to a walk specialised on the driving storage so the inner loop has no branch on it.
    ((driver == I ? walk<I>(fn) : void()), ...);
  }

  template <std::size_t D, typename Fn>
  void walk(Fn& fn) {
    using DriverT = std::tuple_element_t<D, std::tuple<Ts...>>;
    auto* drive = std::get<storage_of<DriverT>*>(storages_);
    const std::size_t n = drive->slot_count();
    for (std::size_t pos = 0; pos < n; ++pos) {
      Entity e = drive->slot_entity(pos);
      if (e.is_null()) continue;
      // one sparse lookup per other storage: it both tests membership and finds the component
      std::tuple<std::remove_const_t<Ts>*...> ptrs{lookup<D, Ts>(e, pos)...};
      if (!all_found(ptrs, std::index_sequence_for<Ts...>{})) continue;
      invoke(fn, e, ptrs, std::index_sequence_for<Ts...>{});
    }
  }

  template <std::size_t D, typename T>
  std::remove_const_t<T>* lookup(Entity e, std::size_t pos) {
    constexpr std::size_t I = index_of<std::remove_const_t<T>>();
    auto* s = std::get<I>(storages_);
    if constexpr (I == D) return &s->slot_data(pos);
    else return s->find(e);
  }

  template <typename Tuple, std::size_t... I>
  static bool all_found(const Tuple& ptrs, std::index_sequence<I...>) {
    return ((std::get<I>(ptrs) != nullptr) && ...);
  }

  template <typename Fn, typename Tuple, std::size_t... I>
  void invoke(Fn& fn, Entity e, const Tuple& ptrs, std::index_sequence<I...>) {
    if constexpr (std::is_invocable_v<Fn&, Entity, Ts&...>) {
      fn(e, static_cast<std::tuple_element_t<I, std::tuple<Ts...>>&>(*std::get<I>(ptrs))...);
    } else {
      fn(static_cast<std::tuple_element_t<I, std::tuple<Ts...>>&>(*std::get<I>(ptrs))...);
    }
  }

  std::tuple<storage_of<Ts>*...> storages_;
};

}  // namespace engine::ecs
