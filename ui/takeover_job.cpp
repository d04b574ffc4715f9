#include "ui/takeover_job.h"

#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/util/log.h"

namespace pac {

TakeoverJob::TakeoverJob(std::string who) : who_(std::move(who)), job_(who_ + " takeover", BackgroundJob::Priority::kGui) {}

void TakeoverJob::Start(std::function<TakeoverPolicy()> make, const EnvSpec& spec, int after, const TaskOptions& options) {
  job_.Start([this, make = std::move(make), spec, after, options](BackgroundJob::Control& job) {
    try {
      EglContext context;  // this thread's own GL context and renderer
      Renderer renderer;
      const TakeoverPolicy policy = make();
      const auto task = MakeTask(spec.task, options);
      TaskIntent in = TakeoverIntent(policy, *task, spec, after, renderer, job.cancel_flag());
      std::lock_guard lock(mu_);
      status_ = "the " + who_ + "'s " + std::to_string(in.decisions.size()) + " decisions: watch, and take over when you will";
      ready_ = std::move(in);
    } catch (const std::exception& e) {
      std::lock_guard lock(mu_);
      status_ = "cannot run the " + who_ + " here: " + e.what();
      LogError(who_ + ": " + status_);
    }
  });
}

std::optional<TaskIntent> TakeoverJob::TakeReady() {
  std::lock_guard lock(mu_);
  std::optional<TaskIntent> out;
  out.swap(ready_);
  return out;
}

std::string TakeoverJob::status() const {
  std::lock_guard lock(mu_);
  return status_;
}

}  // namespace pac
