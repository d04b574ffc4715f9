// A consumer of the installed pacstudio package: the bound calculator and an
// expert rollout of push-easy's test environment 0, through the headers
// under PREFIX/include/pacstudio and the imported target pacstudio::core.
// Prints one line per result; exit 1 when a result is not what it must be.
#include <cmath>
#include <cstdio>

#include "core/pacbayes/bounds.h"
#include "core/render/gl_context.h"
#include "core/render/renderer.h"
#include "core/tasks/task.h"

int main() {
  // The paper's push numbers: KL 2, empirical cost 0.1, N = 1000, m = 10.
  const pac::BoundReport b = pac::ComputeBounds(2.0, 0.1, 1000, 10, 0.009, 0.001);
  std::printf("bound: R %.6f maurer %.6f c_bar %.6f c_bound %.6f\n", b.R, b.maurer, b.c_bar, b.c_bound);
  // The inverse KL bound is at least the cost it is computed from, below 1.
  if (!(b.c_bound > 0.1 && b.c_bound < 1.0 && b.c_bar >= 0.1 && std::isfinite(b.R))) return 1;

  pac::EglContext context;  // no display needed
  pac::Renderer renderer;   // its shaders come from PACSTUDIO_ASSETS
  const auto task = pac::MakeTask("push-easy");
  const pac::EnvSpec spec = task->Sample(pac::kTestStream, 0);
  const auto env = task->Make(spec, &renderer);
  const pac::EpisodeTrace trace =
      pac::RunEpisode(*env, [&](const pac::Observation&) { return task->ExpertAction(*env, 0); });
  std::printf("rollout: push-easy test env 0, expert: %s, cost %.4f, %d decisions\n", trace.success ? "success" : "failure",
              trace.cost, trace.decisions);
  return trace.finished && trace.decisions > 0 ? 0 : 1;
}
