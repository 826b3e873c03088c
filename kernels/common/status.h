// Status: the error value every fallible irtrack call returns (no exceptions cross the core API).
#pragma once

#include <string>
#include <utility>

namespace irtrack {

// An empty message means success. Messages name the thing that was wrong (file, entry, field).
class Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(std::move(message), true); }

  bool ok() const { return !failed_; }
  const std::string& message() const { return message_; }

  // Prefixes context ("reading a.json: ...") while keeping the original cause.
  Status& prefix(const std::string& context) {
    if (failed_) message_ = context + ": " + message_;
    return *this;
  }

 private:
  Status(std::string message, bool failed) : message_(std::move(message)), failed_(failed) {}
  std::string message_;
  bool failed_ = false;
};

}  // namespace irtrack

#define IRTRACK_RETURN_IF_ERROR(expr)            \
  do {                                           \
    ::irtrack::Status irtrack_status_ = (expr);  \
    if (!irtrack_status_.ok()) return irtrack_status_; \
  } while (0)
