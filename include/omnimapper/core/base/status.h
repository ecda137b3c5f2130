// Status and Result: the error type used at I/O and configuration boundaries.
//
// Contract: a failed Status carries a human-readable message that names the
// file, line or key involved and what was expected. Algorithms report their
// outcomes as data (see UpdateStats); exceptions are only thrown by the CLI.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace omnimapper::core {

/// Success or an error message. Cheap to copy when OK.
class Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Error(std::string message) {
    Status s;
    s.message_ = std::move(message);
    s.ok_ = false;
    return s;
  }
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const std::string& message() const { return message_; }

 private:
  bool ok_ = true;
  std::string message_;
};

/// A value or an error message (an `expected`-style type for C++17).
template <typename T>
class Result {
 public:
  Result(T value) : data_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Status error) : data_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<T>(data_); }
  T& value() & { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  /// The error message; empty when ok().
  std::string error() const { return ok() ? std::string() : std::get<Status>(data_).message(); }
  Status status() const { return ok() ? Status::Ok() : std::get<Status>(data_); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace omnimapper::core
