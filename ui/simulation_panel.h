#pragma once
// The Simulation section (GUI thread): play and pause, step and reset (a
// scene's simulation; a task's episode resets from its own section), the
// real-time factor, the physics' statistics, the moving bodies' positions and
// the robots' joints. It reads the snapshot and sends its intents to
// whichever runner drives the view: a scene's SimRunner or a task's
// TaskRunner (exactly one of the two is given).
#include "core/scene/scene.h"
#include "core/sim/sim_runner.h"
#include "core/tasks/task_runner.h"

namespace pac {

// Play, pause and the real-time factor go to whichever runner drives the view.
void PostPlay(SimRunner* sim, TaskRunner* task, bool play);

class SimulationPanel {
 public:
  void Draw(const SceneDesc& scene, const SimSnapshot& snap, SimRunner* sim, TaskRunner* task);

 private:
  float rtf_ = 1.0f;
};

}  // namespace pac
