#pragma once
// The command-line verbs. Each returns the process exit code; bad input is
// thrown as UsageError (exit 2), other failures as std::exception (exit 1).
#include <optional>
#include <string>
#include <vector>

#include "core/render/gl_context.h"

namespace pac {

struct RenderVerbOptions {
  std::string scene = "tabletop";
  std::string camera = "task";
  std::string out_dir;
  int steps = 0;                     // physics steps before rendering
  std::optional<int> width, height;  // override the camera's size
  GraphicsMode gfx = GraphicsMode::kEgl;
};
int RunRenderVerb(const RenderVerbOptions& options);

struct BenchVerbOptions {
  std::string which = "all";  // all | render | physics
  double seconds = 2.0;       // measuring time per figure
};
int RunBenchVerb(const BenchVerbOptions& options);

struct InspectVerbOptions {
  std::string urdf;
  std::vector<std::string> search_paths;  // folders for package:// and relative meshes
  bool json = false;
};
int RunInspectVerb(const InspectVerbOptions& options);

}  // namespace pac
