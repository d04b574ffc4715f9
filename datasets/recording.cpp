#include "datasets/recording.h"

#include "core/util/version.h"

#include "core/sim/world.h"
#include "core/util/error.h"
#include "core/util/log.h"

namespace pac {

bool ExpertSource(const std::string& source) { return source != kTeleoperationSource && source != kOperatorSource; }

nlohmann::json RecordingEnvArgs(const RecordingPlan& p) {
  const auto task = MakeTask(p.task);
  nlohmann::json args{{"task", p.task},
                      {"task_config", TaskOptionsJson(p.options)},
                      {"seed", p.seed},
                      {"envs", {p.env_begin, p.env_end}},
                      {"per_env", p.per_env},
                      {"source", p.source},
                      {"observation_camera", ObservationCameraJson(*task)},
                      {"software", std::string("pacstudio ") + SoftwareVersion()}};
  // robomimic's environment metadata (its FileUtils.get_env_metadata_from_dataset
  // returns this JSON; EnvUtils reads env_name, type and env_kwargs): type 2,
  // robomimic's EnvType.GYM_TYPE, the closest of its kinds (reset, step,
  // observations as a dict), under the name a gym registration of pacstudio's
  // task would carry. robomimic trains on the file with its rollouts off; a
  // rollout would ask gym for that name, which pacstudio does not register.
  args["env_name"] = "pacstudio/" + p.task;
  args["type"] = 2;
  args["env_kwargs"] = {{"task", p.task}, {"task_config", TaskOptionsJson(p.options)}, {"seed", p.seed}};
  // Demos the scripted expert made say which version of it (Task::expert_version).
  if (ExpertSource(p.source)) args["expert_version"] = task->expert_version();
  if (p.source == kOperatorSource) args["operator"] = p.operator_args;
  return args;
}

Dataset OpenForRecording(const RecordingPlan& p) {
  if (p.seed == kTrainStream || p.seed == kTestStream) {
    throw UsageError("recording demonstrations on the " + StreamName(p.seed) + " stream (stream " + std::to_string(p.seed) + ") into " +
                     p.file.string() + " is refused: a prior trained on them could not be fine-tuned, bounded or tested there; record on stream " +
                     std::to_string(kDemoStream) + " (the demonstrations') or another stream that is neither " + std::to_string(kTrainStream) +
                     " nor " + std::to_string(kTestStream));
  }
  if (!std::filesystem::exists(p.file)) return Dataset::Create(p.file, RecordingEnvArgs(p));
  if (!p.resume) throw UsageError("dataset " + p.file.string() + " exists: pass --resume to add to it, or remove it");
  Dataset d = Dataset::Open(p.file);
  const std::string task = d.env_args().value("task", std::string());
  if (task != p.task) throw UsageError("dataset " + p.file.string() + " holds task '" + task + "', not '" + p.task + "'");
  const auto task_model = MakeTask(task);
  const std::string camera = ObservationCameraMismatch(*task_model, d.env_args().value("observation_camera", nlohmann::json()));
  if (!camera.empty()) throw UsageError("dataset " + p.file.string() + ": its demos were " + camera + ": record into a new file");
  // The scripted expert's demos are not mixed across its versions (a file from before datasets named it: version 1).
  const std::string had_source = d.env_args().value("source", std::string());
  if ((p.source == kOperatorSource) != (had_source == kOperatorSource)) {
    throw UsageError("dataset " + p.file.string() + " holds demos of source '" + had_source + "': the " +
                     (p.source == kOperatorSource ? "simulated operator's demos go" : "'" + p.source + "' demos go") + " into a file of their own");
  }
  if (p.source == kOperatorSource && d.env_args().value("operator", nlohmann::json()) != p.operator_args) {
    throw UsageError("dataset " + p.file.string() + ": its operator demos were made with " + d.env_args().value("operator", nlohmann::json()).dump() +
                     ", not " + p.operator_args.dump() + ": record into a new file");
  }
  if (ExpertSource(p.source) && ExpertSource(had_source)) {
    const int had = d.env_args().value("expert_version", 1), now = task_model->expert_version();
    if (had != now)
      throw UsageError("dataset " + p.file.string() + ": its demos were made by version " + std::to_string(had) + " of the " + task +
                       " expert, this is version " + std::to_string(now) + ": record into a new file");
  }
  return d;
}

DemoRecorder::DemoRecorder(RecordingPlan plan) : plan_(std::move(plan)), data_(OpenForRecording(plan_)) {
  if (plan_.per_env < 1) throw UsageError("demos per environment must be at least 1");
  if (plan_.env_end <= plan_.env_begin) throw UsageError("the environment range is empty");
  cursor_ = plan_.env_begin;
  Count();
}

void DemoRecorder::Count() {
  kept_.clear();
  for (const auto& d : data_.demos()) {
    if (d.env.seed == plan_.seed) ++kept_[d.env.index];
  }
}

int DemoRecorder::kept_in(std::int64_t env) const {
  const auto it = kept_.find(env);
  return it == kept_.end() ? 0 : it->second;
}

int DemoRecorder::kept() const {
  int n = 0;
  for (std::int64_t i = plan_.env_begin; i < plan_.env_end; ++i) n += std::min(kept_in(i), plan_.per_env);
  return n;
}

std::optional<std::int64_t> DemoRecorder::current_env() const {
  for (std::int64_t i = cursor_; i < plan_.env_end; ++i) {
    if (kept_in(i) < plan_.per_env) return i;
  }
  return std::nullopt;
}

bool DemoRecorder::Save(const Task& task, const HandEpisode& episode, Renderer& renderer) {
  const DemoRecord r = RecordHandEpisode(task, episode, renderer);
  if (!r.success && !plan_.keep_failed) return false;
  data_.Append(r);
  written_.push_back(data_.demos().back().name);
  ++saved_;
  Count();
  return true;
}

bool DemoRecorder::DiscardLast() {
  if (written_.empty()) return false;
  const std::string name = written_.back();
  written_.pop_back();
  // Compacting renumbers the demos after it: this session's later names shift down by one.
  data_.Delete({name});
  const int removed = std::stoi(name.substr(5));
  for (auto& w : written_) {
    const int k = std::stoi(w.substr(5));
    if (k > removed) w = "demo_" + std::to_string(k - 1);
  }
  --saved_;
  Count();
  return true;
}

void DemoRecorder::SkipEnvironment() {
  if (const auto e = current_env()) cursor_ = *e + 1;
}

}  // namespace pac
