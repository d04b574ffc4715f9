#pragma once
// Error types shared by every layer. The command line maps UsageError to exit
// code 2 (bad input) and every other std::exception to exit code 1.
#include <stdexcept>
#include <string>

namespace pac {

// The user asked for something that does not exist or is malformed
// (an unknown scene, a bad option value, a bad config file).
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& what) : std::runtime_error(what) {}
};

// A graphics context could not be made (no display, no EGL device...).
class GraphicsError : public std::runtime_error {
 public:
  explicit GraphicsError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace pac
