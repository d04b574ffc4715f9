#pragma once
// A policy's run for a takeover (core/learn/takeover.h), as the studio's
// Prior and Posterior sections start it: the policy loaded and its
// decisions computed by a job of its own at the GUI's priority (a person
// waits on them), in the job's own GL context; then the GUI thread posts
// the intent to the task runner, which runs it live until the person takes
// over.
#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include "core/learn/takeover.h"
#include "core/tasks/task_runner.h"
#include "ui/background_job.h"

namespace pac {

class TakeoverJob {
 public:
  // `who` names the policy in the status line and the log: "prior", "posterior sample".
  explicit TakeoverJob(std::string who);
  ~TakeoverJob() { job_.Stop(); }  // the job's thread is joined before the state it writes goes
  TakeoverJob(const TakeoverJob&) = delete;
  TakeoverJob& operator=(const TakeoverJob&) = delete;

  // Loads the policy with `make` (a missing or refused checkpoint is said in
  // the status and logged) and computes its decisions in `spec` up to
  // `after` (negative: to the episode's end). Nothing while a run is in flight.
  void Start(std::function<TakeoverPolicy()> make, const EnvSpec& spec, int after, const TaskOptions& options);
  bool running() const { return job_.running(); }
  void Stop() { job_.Stop(); }

  // The computed intent, once (empty until it is ready, and after).
  std::optional<TaskIntent> TakeReady();
  // What the last run said: how many decisions it computed, or why it could not.
  std::string status() const;

 private:
  std::string who_;
  BackgroundJob job_;
  mutable std::mutex mu_;
  std::optional<TaskIntent> ready_;  // guarded by mu_
  std::string status_;               // guarded by mu_
};

}  // namespace pac
