#pragma once
// Span2D<T>: a non-owning row-major view of a frames x features matrix (Motion-Matching's slice2d).
// Bounds are checked in debug builds. Array2D<T> owns such data and converts to a Span2D.

#include <engine/core/assert.hpp>

#include <cstddef>
#include <span>
#include <type_traits>
#include <vector>

namespace engine::core {

template <typename T>
class Span2D {
 public:
  Span2D() = default;
  /// data must hold rows * cols elements.
  Span2D(T* data, std::size_t rows, std::size_t cols) : data_(data), rows_(rows), cols_(cols) {}
  template <typename U, typename = std::enable_if_t<std::is_same_v<const U, T>>>
  Span2D(Span2D<U> other) : data_(other.data()), rows_(other.rows()), cols_(other.cols()) {}  // NOLINT

  std::size_t rows() const { return rows_; }
  std::size_t cols() const { return cols_; }
  std::size_t size() const { return rows_ * cols_; }
  bool empty() const { return size() == 0; }
  T* data() const { return data_; }

  T& operator()(std::size_t row, std::size_t col) const {
    ENGINE_DEBUG_ASSERT(row < rows_ && col < cols_, "Span2D index out of range");
    return data_[row * cols_ + col];
  }
  /// Row `row` as a span of cols() elements; row must be in [0, rows()).
  std::span<T> row(std::size_t row) const {
    ENGINE_DEBUG_ASSERT(row < rows_, "Span2D row out of range");
    return {data_ + row * cols_, cols_};
  }
  std::span<T> flat() const { return {data_, size()}; }

 private:
  T* data_ = nullptr;
  std::size_t rows_ = 0;
  std::size_t cols_ = 0;
};

template <typename T>
class Array2D {
 public:
  Array2D() = default;
  Array2D(std::size_t rows, std::size_t cols, T fill = T{}) : rows_(rows), cols_(cols), data_(rows * cols, fill) {}

  void resize(std::size_t rows, std::size_t cols, T fill = T{}) {
    rows_ = rows;
    cols_ = cols;
    data_.assign(rows * cols, fill);
  }
  std::size_t rows() const { return rows_; }
  std::size_t cols() const { return cols_; }
  std::size_t size() const { return data_.size(); }
  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  std::vector<T>& storage() { return data_; }
  const std::vector<T>& storage() const { return data_; }

  T& operator()(std::size_t r, std::size_t c) { return view()(r, c); }
  const T& operator()(std::size_t r, std::size_t c) const { return view()(r, c); }
  std::span<T> row(std::size_t r) { return view().row(r); }
  std::span<const T> row(std::size_t r) const { return view().row(r); }

  Span2D<T> view() { return {data_.data(), rows_, cols_}; }
  Span2D<const T> view() const { return {data_.data(), rows_, cols_}; }
  operator Span2D<T>() { return view(); }               // NOLINT
  operator Span2D<const T>() const { return view(); }   // NOLINT

 private:
  std::size_t rows_ = 0;
  std::size_t cols_ = 0;
  std::vector<T> data_;
};

}  // namespace engine::core
