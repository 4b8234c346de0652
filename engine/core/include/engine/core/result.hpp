#pragma once
// Result<T>: an expected-like holder of either a value or a core::Error.
// std::expected is C++23 and not in g++ 12's C++20 mode, so this is a small stand-in
// with the same spelling for the parts we use (has_value, value, error, operator*, ->).

#include <engine/core/assert.hpp>
#include <engine/core/error.hpp>

#include <fmt/core.h>

#include <utility>
#include <variant>

namespace engine::core {

/// Wraps an Error so that `return unexpected(...)` reads like std::expected.
struct Unexpected {
  Error error;
};

inline Unexpected unexpected(Error e) { return Unexpected{std::move(e)}; }
inline Unexpected unexpected(ErrorCode code, std::string message) {
  return Unexpected{Error{code, std::move(message)}};
}
template <typename... Args>
Unexpected fail(ErrorCode code, fmt::format_string<Args...> f, Args&&... args) {
  return Unexpected{Error{code, fmt::format(f, std::forward<Args>(args)...)}};
}

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : storage_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit like expected
  Result(Unexpected u) : storage_(std::in_place_index<1>, std::move(u.error)) {}  // NOLINT

  bool has_value() const { return storage_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & {
    check();
    return std::get<0>(storage_);
  }
  const T& value() const& {
    check();
    return std::get<0>(storage_);
  }
  T&& value() && {
    check();
    return std::get<0>(std::move(storage_));
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const {
    ENGINE_ASSERT(!has_value(), "Result::error() called on a value");
    return std::get<1>(storage_);
  }
  template <typename U>
  T value_or(U&& fallback) const& {
    return has_value() ? std::get<0>(storage_) : static_cast<T>(std::forward<U>(fallback));
  }

 private:
  void check() const {
    if (!has_value()) throw FatalError("Result::value() on error: " + std::get<1>(storage_).to_string());
  }
  std::variant<T, Error> storage_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Unexpected u) : error_(std::move(u.error)), ok_(false) {}  // NOLINT
  bool has_value() const { return ok_; }
  explicit operator bool() const { return ok_; }
  void value() const {
    if (!ok_) throw FatalError("Result::value() on error: " + error_.to_string());
  }
  const Error& error() const {
    ENGINE_ASSERT(!ok_, "Result::error() called on success");
    return error_;
  }

 private:
  Error error_;
  bool ok_ = true;
};

using Status = Result<void>;

}  // namespace engine::core

/// Propagates an error from an expression returning Result<...>; evaluates to nothing.
#define ENGINE_TRY_STATUS(expr)                                                  \
  do {                                                                           \
    auto engine_try_result_ = (expr);                                            \
    if (!engine_try_result_) return ::engine::core::unexpected(engine_try_result_.error()); \
  } while (0)

#define ENGINE_TRY_CAT_(a, b) a##b
#define ENGINE_TRY_CAT(a, b) ENGINE_TRY_CAT_(a, b)
/// Declares `var`, a reference to the value of an expression returning Result<T>, or returns the
/// expression's error from the enclosing function (which returns a Result or Status):
///   ENGINE_TRY(clips, assets::motion_load(path));  // then clips.front(), std::move(clips)
#define ENGINE_TRY(var, expr)                                                               \
  auto ENGINE_TRY_CAT(engine_try_value_, __LINE__) = (expr);                                \
  if (!ENGINE_TRY_CAT(engine_try_value_, __LINE__))                                         \
    return ::engine::core::unexpected(ENGINE_TRY_CAT(engine_try_value_, __LINE__).error()); \
  auto& var = *ENGINE_TRY_CAT(engine_try_value_, __LINE__)
