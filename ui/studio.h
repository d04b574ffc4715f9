#pragma once
// The desktop studio: a GLFW window with Dear ImGui panels over the core.
// With --gfx egl it draws the same frames offscreen (for screenshots in CI).
#include <cstdint>
#include <string>
#include <vector>

#include "core/render/gl_context.h"
#include "core/tasks/task.h"
#include "ui/recording_panel.h"

namespace pac {

struct StudioOptions {
  std::string scene = "tabletop";
  int width = 1280;          // window size in screen pixels
  int height = 800;
  int frames = 0;            // > 0: quit after this many frames
  std::string screenshot;    // non-empty: save the last frame (whole window) as PNG
  bool start_paused = false;
  std::string task;          // non-empty: the task mode (grasp), instead of a scene
  std::uint64_t seed = 0;    // task mode: the environment stream
  std::int64_t env = 0;      // task mode: the environment index
  int run_expert_demo = -1;  // task mode: >= 0 starts this expert demo at once
  TaskOptions task_options;  // task mode: --objects, --object-scale, --task-config
  GraphicsMode gfx = GraphicsMode::kWindow;
  double quit_after_s = 0.0; // > 0: quit (after the screenshot) once this much wall time has passed
  // Non-empty: quit (after the screenshot) a few frames after log lines that
  // match these regular expressions (ECMAScript, searched), in this order, so that the screen shows what they
  // report; quit_after_s is then the limit, past which the studio gives up
  // with exit 1. Tests wait for the work they check this way, not for a time.
  std::vector<std::string> quit_when_logged;
  // Teleoperation and recording (task mode).
  std::string spacemouse_config;  // SpaceMouse settings JSON (devices/spacemouse.h)
  std::string key_script;         // scripted keys, as 'teleop --keys' reads them (tests, demos)
  RecordingDefaults record;       // the recording panel's file, environments, demos per environment
  std::string dataset_file;       // the dataset panel's file (default: the recording file)
  int replay_demo = -1;           // >= 0: replay this demo of it at once
  std::string prior_folder;       // the Prior section's checkpoint folder, opened with the latent explorer on
  std::string posterior_folder;   // the Posterior section's folder, opened with the Samples view on
  double plan_target = 0.0;       // > 0: the Guarantee planner section opens with this guaranteed-success target
  std::int64_t find_hard_begin = 0, find_hard_end = 0;  // begin < end: its finder scans these test environments at once and opens the hardest
  // Jobs started at once, as their buttons would start them (tests, the soak).
  std::string train_prior_folder;  // the Prior section trains (or resumes) into it, on the Dataset section's file
  int prior_epochs = 0;            // > 0: to this many epochs (else the section's default)
  int evaluate_prior = 0;          // > 0: the Prior section evaluates its checkpoint on this many validation environments
  int takeover_at = -1;            // >= 0: the Prior section runs its explorer's policy here (with no prior_folder: the Posterior section a posterior sample) and takes over after this many decisions
  int retrain_epochs = 0;          // > 0, with takeover_at: a saved correction retrains the prior at once, for this many epochs
  std::string fine_tune_folder;    // the Posterior section fine-tunes the Prior section's checkpoint into it
  int nes_envs = 0, nes_epochs = 0;  // > 0: its N and epochs (else the section's defaults)
  double stats_every_s = 0.0;      // > 0: log the frame rate and the resident memory this often
};

// Runs until the window closes (or `frames` frames); returns the exit code.
int RunStudio(const StudioOptions& options);

}  // namespace pac
