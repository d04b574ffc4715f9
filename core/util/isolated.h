#pragma once
// Work on a file the user brought, through a library that can loop forever or
// crash on a damaged file (assimp's importers, HDF5; the fuzzers found both),
// runs in a child process with a time limit: a hang or a crash there becomes
// an answer the caller turns into an error naming the file, and the studio or
// a long job that read the file lives on.
#include <functional>
#include <string>

namespace pac {

struct IsolatedResult {
  enum class Status {
    kOk,        // `work` returned; bytes is what it returned
    kError,     // `work` threw; bytes is the exception's message
    kTimedOut,  // killed when the limit passed
    kCrashed,   // ended by a signal (signal says which)
    kNoAnswer,  // ended without a whole answer
  };
  Status status = Status::kNoAnswer;
  int signal = 0;
  std::string bytes;
};

// Runs `work` in a forked child and waits at most `limit_s` seconds for its
// answer. Throws ResourceError when no child can be started.
IsolatedResult RunIsolated(const std::function<std::string()>& work, double limit_s);

// The time limit for reading one file the user brought:
// PACSTUDIO_READ_TIMEOUT_S seconds, 300 when unset. Throws UsageError on a
// value that is not a positive number.
double ReadTimeLimitSeconds();

// "did not finish within N s (PACSTUDIO_READ_TIMEOUT_S sets the limit)" or
// "crashed (signal N)": what a result that is not kOk or kError says.
std::string DescribeFailure(const IsolatedResult& r, double limit_s);

}  // namespace pac
