#include "ui/background_job.h"

#include "core/util/allocator.h"
#include "core/util/log.h"
#include "core/util/thread_priority.h"

namespace pac {

void BackgroundJob::Control::Progress(double done, double total, const std::string& status) {
  std::lock_guard lock(job_.mu_);
  job_.state_.done = done;
  job_.state_.total = total;
  if (!status.empty()) job_.state_.status = status;
}

BackgroundJob::BackgroundJob(std::string name, Priority priority) : name_(std::move(name)), priority_(priority) {}

BackgroundJob::~BackgroundJob() { Stop(); }

void BackgroundJob::Stop() {
  cancel_ = true;
  if (thread_.joinable()) thread_.join();
}

bool BackgroundJob::Start(std::function<void(Control&)> work) {
  if (running_) return false;
  if (thread_.joinable()) thread_.join();  // the last run has ended: running_ is false
  cancel_ = false;
  running_ = true;
  {
    std::lock_guard lock(mu_);
    state_.done = state_.total = 0.0;
    state_.status.clear();
    state_.error.clear();
  }
  thread_ = std::jthread([this, work = std::move(work)] {
    if (priority_ == Priority::kLowered) LowerThisThreadsPriority();  // the GUI keeps its frame rate
    Control control(*this);
    std::string error;
    try {
      work(control);
    } catch (const std::exception& e) {
      error = e.what();
      LogError(name_ + ": " + error);
    }
    ReturnFreeMemory();  // a training's peak is not held by the studio after it
    {
      std::lock_guard lock(mu_);
      state_.error = error;
      ++state_.finished;
    }
    running_ = false;
  });
  return true;
}

BackgroundJob::State BackgroundJob::state() const {
  std::lock_guard lock(mu_);
  State s = state_;
  s.running = running_;
  return s;
}

}  // namespace pac
