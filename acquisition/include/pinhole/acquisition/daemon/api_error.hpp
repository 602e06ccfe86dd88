#pragma once
// An error the API answers with a given HTTP status and a one-line message.

#include <stdexcept>
#include <string>

namespace pinhole::acquisition::daemon {

class ApiError : public std::runtime_error {
 public:
  ApiError(int http_status, const std::string& message) : std::runtime_error(message), status_(http_status) {}
  int status() const { return status_; }

 private:
  int status_;
};

}  // namespace pinhole::acquisition::daemon
