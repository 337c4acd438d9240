// lightshafts: errors as values at the API boundary.
#pragma once

#include <vulkan/vulkan.h>

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace lightshafts {

struct Error {
  std::string message;              // one sentence naming the cause (a key, a feature, a call)
  VkResult vkResult = VK_SUCCESS;   // the failing Vulkan call's result, if any
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}
  Result(Error error) : v_(std::move(error)) {}
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}
  static Status success() { return {}; }
  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

}  // namespace lightshafts
