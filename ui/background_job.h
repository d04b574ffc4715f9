#pragma once
// The one type of the studio's long jobs. A job is a function run off the
// GUI thread, on its own thread; a long one at lowered priority
// (core/util/thread_priority.h), so that the frame rate holds while it
// works, one the user waits on (a view of the environment on screen, a
// save) at the GUI's own. The GUI thread starts it, reads its progress and asks it to stop;
// the job reports through its Control and checks cancelled() between its
// units of work. A job that throws ends failed, its message kept and logged.
// Starting a job while it runs is refused.
//
// The studio's jobs, each on its own thread, and what cancel means:
// | section   | job                      | priority | progress              | cancel                                              |
// | Prior     | training, retraining     | lowered  | epochs of the run     | after the batch in flight; the epoch is not written, Resume starts it again |
// | Prior     | evaluation               | lowered  | validation episodes   | between episodes                                     |
// | Prior     | a takeover's decisions   | the GUI's| (one episode)         | between decisions                                    |
// | Prior     | saving a correction      | the GUI's| (one demo)            | none: a demo is written whole or not at all          |
// | Posterior | NES fine-tuning          | lowered  | rollouts of the epoch | after the rollouts in flight; the epoch is redone on resume |
// | Posterior | the Samples view         | the GUI's| (2 K episodes)        | when the studio closes                               |
// | Posterior | a sample's decisions     | the GUI's| (one episode)         | between decisions                                    |
// | Posterior | the hard-environment scan| lowered  | rollouts              | between rollouts                                     |
// | Recording | saving a finished episode| the GUI's| (one demo)            | none: a demo is written whole or not at all          |
// (The latent explorer's rollouts are a worker that takes requests, the
// newest replacing older ones: prior_panel.h.)
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace pac {

class BackgroundJob {
 public:
  // What the job's function sees: its cancel flag and its progress.
  class Control {
   public:
    bool cancelled() const { return job_.cancel_; }
    const std::atomic<bool>* cancel_flag() const { return &job_.cancel_; }
    // done of total units, and a line saying what is being done (kept when empty).
    void Progress(double done, double total, const std::string& status = {});

   private:
    friend class BackgroundJob;
    explicit Control(BackgroundJob& job) : job_(job) {}
    BackgroundJob& job_;
  };

  struct State {
    bool running = false;
    double done = 0.0, total = 0.0;
    std::string status;       // the last Progress line
    std::string error;        // the last run's failure; empty if it did not fail
    std::uint64_t finished = 0;  // runs that ended (done, cancelled or failed)
    double fraction() const { return total > 0.0 ? done / total : 0.0; }
  };

  enum class Priority { kLowered, kGui };
  // `name` says which job in the log ("prior training").
  explicit BackgroundJob(std::string name, Priority priority = Priority::kLowered);
  ~BackgroundJob();  // cancels and joins
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;

  // Runs `work` on a new thread; false (nothing started) while a run is in flight.
  bool Start(std::function<void(Control&)> work);
  void Cancel() { cancel_ = true; }
  // Cancels and waits for the thread (the panel's destructor, before the members the job uses go).
  void Stop();
  bool running() const { return running_; }
  State state() const;

 private:
  std::string name_;
  Priority priority_;
  std::atomic<bool> cancel_{false}, running_{false};
  mutable std::mutex mu_;
  State state_;  // guarded by mu_
  std::jthread thread_;
};

}  // namespace pac
