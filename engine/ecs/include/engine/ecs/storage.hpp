#pragma once
// Sparse-set storage for one component type: components are contiguous (data_ parallel to
// dense_), lookup is sparse_[entity.index] -> position. While a view iterates (locked), a
// removal leaves a tombstone instead of swapping the last element in, so iteration never skips
// or revisits an element; the holes are compacted, order kept, when the last lock is released.

#include <engine/core/assert.hpp>
#include <engine/ecs/entity.hpp>

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

namespace engine::ecs {

class StorageBase {
 public:
  virtual ~StorageBase() = default;
  virtual bool remove(Entity e) = 0;
  virtual bool contains(Entity e) const = 0;
  /// Number of live components (tombstones excluded).
  virtual std::size_t size() const = 0;
  virtual void lock() = 0;
  virtual void unlock() = 0;
};

template <typename T>
class Storage final : public StorageBase {
  static_assert(!std::is_const_v<T> && !std::is_reference_v<T>, "store plain component types");
  static constexpr std::uint32_t npos = std::numeric_limits<std::uint32_t>::max();

 public:
  template <typename... Args>
  T& emplace(Entity e, Args&&... args) {
    if (T* existing = find(e)) {
      *existing = T{std::forward<Args>(args)...};
      return *existing;
    }
    if (e.index >= sparse_.size()) sparse_.resize(std::size_t(e.index) + 1, npos);
    sparse_[e.index] = static_cast<std::uint32_t>(dense_.size());
    dense_.push_back(e);
    if constexpr (std::is_aggregate_v<T>) {
      data_.push_back(T{std::forward<Args>(args)...});
    } else {
      data_.emplace_back(std::forward<Args>(args)...);
    }
    return data_.back();
  }

  bool remove(Entity e) override {
    std::uint32_t pos = position(e);
    if (pos == npos) return false;
    sparse_[e.index] = npos;
    if (locks_ > 0) {
      dense_[pos] = null_entity;
      if constexpr (std::is_default_constructible_v<T> && std::is_move_assignable_v<T>) data_[pos] = T{};
      ++holes_;
      return true;
    }
    std::uint32_t last = static_cast<std::uint32_t>(dense_.size() - 1);
    if (pos != last) {
      dense_[pos] = dense_[last];
      data_[pos] = std::move(data_[last]);
      sparse_[dense_[pos].index] = pos;
    }
    dense_.pop_back();
    data_.pop_back();
    return true;
  }

  bool contains(Entity e) const override { return position(e) != npos; }
  std::size_t size() const override { return dense_.size() - holes_; }

  T* find(Entity e) {
    std::uint32_t pos = position(e);
    return pos == npos ? nullptr : &data_[pos];
  }
  const T* find(Entity e) const {
    std::uint32_t pos = position(e);
    return pos == npos ? nullptr : &data_[pos];
  }
  /// e must hold this component.
  T& get_unchecked(Entity e) { return data_[sparse_[e.index]]; }

  /// Raw slots, tombstones included (null_entity); for views.
  std::size_t slot_count() const { return dense_.size(); }
  Entity slot_entity(std::size_t pos) const { return dense_[pos]; }
  T& slot_data(std::size_t pos) { return data_[pos]; }

  void lock() override { ++locks_; }
  void unlock() override {
    ENGINE_ASSERT(locks_ > 0, "Storage::unlock without lock");
    if (--locks_ == 0 && holes_ > 0) compact();
  }

 private:
  std::uint32_t position(Entity e) const {
    if (e.index >= sparse_.size()) return npos;
    std::uint32_t pos = sparse_[e.index];
    return (pos != npos && dense_[pos] == e) ? pos : npos;
  }

  void compact() {
    std::size_t write = 0;
    for (std::size_t read = 0; read < dense_.size(); ++read) {
      if (dense_[read].is_null()) continue;
      if (write != read) {
        dense_[write] = dense_[read];
        data_[write] = std::move(data_[read]);
      }
      sparse_[dense_[write].index] = static_cast<std::uint32_t>(write);
      ++write;
    }
    dense_.erase(dense_.begin() + static_cast<std::ptrdiff_t>(write), dense_.end());
    data_.erase(data_.begin() + static_cast<std::ptrdiff_t>(write), data_.end());
    holes_ = 0;
  }

  std::vector<std::uint32_t> sparse_;
  std::vector<Entity> dense_;
  std::vector<T> data_;
  int locks_ = 0;
  std::size_t holes_ = 0;
};

}  // namespace engine::ecs
