#pragma once
// The error types of every layer. Each says whose problem it is; the command
// line's main() alone maps them to exit codes (docs/CLI.md, "Exit codes"):
//   UsageError     2  the command line asks for something wrong
//   InputError     1  a file or data the user brought is malformed or refused
//   ResourceError  3  the machine cannot give what is needed: a GL context, a
//                     device, disk space, memory, a writable folder
//   InternalError  4  a bug in pacstudio (as is any exception of no type here)
// Worker threads keep the exception they caught (std::exception_ptr) and the
// thread that waits on them rethrows it, so its type survives.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace pac {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// The user asked for something that does not exist or is malformed on the
// command line (an unknown scene, a bad option value).
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& what) : Error(what) {}
};

// A file (or the data in it) that the user brought is malformed, inconsistent
// or out of the limits pacstudio accepts. The message names the file and the
// problem; the two-argument form writes "FILE: PROBLEM".
class InputError : public Error {
 public:
  explicit InputError(const std::string& what) : Error(what) {}
  InputError(const std::filesystem::path& file, const std::string& problem) : Error(file.string() + ": " + problem) {}
};

// The machine cannot provide something the job needs.
class ResourceError : public Error {
 public:
  explicit ResourceError(const std::string& what) : Error(what) {}
};

// A graphics context could not be made (no display, no EGL device...).
class GraphicsError : public ResourceError {
 public:
  explicit GraphicsError(const std::string& what) : ResourceError(what) {}
};

// An invariant of pacstudio's own code does not hold.
class InternalError : public Error {
 public:
  explicit InternalError(const std::string& what) : Error(what) {}
};

}  // namespace pac
