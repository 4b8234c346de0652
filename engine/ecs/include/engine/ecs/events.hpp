#pragma once
// A typed event queue: systems post events, later systems (or the next frame) drain them.
// Draining takes the current batch first, so events posted while draining wait for the next drain.

#include <cstddef>
#include <utility>
#include <vector>

namespace engine::ecs {

template <typename E>
class EventQueue {
 public:
  void post(E event) { pending_.push_back(std::move(event)); }
  template <typename... Args>
  void emplace(Args&&... args) { pending_.emplace_back(std::forward<Args>(args)...); }

  /// Calls fn(E&) for each pending event in posting order, then forgets them.
  template <typename Fn>
  std::size_t drain(Fn&& fn) {
    std::vector<E> batch;
    batch.swap(pending_);
    for (auto& e : batch) fn(e);
    std::size_t n = batch.size();
    batch.clear();
    if (pending_.empty()) pending_.swap(batch);  // keep capacity
    return n;
  }
  /// Takes every pending event.
  std::vector<E> take() { return std::exchange(pending_, {}); }

  std::size_t size() const { return pending_.size(); }
  bool empty() const { return pending_.empty(); }
  void clear() { pending_.clear(); }

 private:
  std::vector<E> pending_;
};

}  // namespace engine::ecs
