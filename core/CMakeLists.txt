# Simulation, scenes, rendering and (later) learning and PAC-Bayes maths.
# No GLFW, no ImGui, no device library.
add_library(pacstudio_core
  util/log.cpp
  util/assets.cpp
  util/rng.cpp
  util/atomic_file.cpp
  util/progress_line.cpp
  util/version.cpp
  util/isolated.cpp
  util/thread_priority.cpp
  util/allocator.cpp
  util/json_read.cpp
  pacbayes/bounds.cpp
  pacbayes/nes.cpp
  pacbayes/estimator.cpp
  pacbayes/paired.cpp
  pacbayes/latent_share.cpp
  pacbayes/certificate.cpp
  pacbayes/plan.cpp
  tasks/task.cpp
  tasks/episode.cpp
  tasks/mug.cpp
  tasks/tabletop_setup.cpp
  tasks/grasp_task.cpp
  tasks/push_task.cpp
  tasks/nav_task.cpp
  tasks/task_runner.cpp
  tasks/operator.cpp
  scene/geometry.cpp
  scene/camera.cpp
  scene/scene.cpp
  scene/mesh_io.cpp
  scene/decompose.cpp
  robot/robot_model.cpp
  robot/kinematics.cpp
  robot/arm_controller.cpp
  sim/world.cpp
  sim/sim_runner.cpp
  render/gl_context.cpp
  render/renderer.cpp
  render/colormap.cpp)
add_library(pacstudio::core ALIAS pacstudio_core)
pacstudio_library_headers(pacstudio_core)
target_compile_definitions(pacstudio_core PRIVATE PACSTUDIO_ASSET_DIR="${PACSTUDIO_ASSET_DIR}")
# The version, from project() alone: only version.cpp sees it (a new version rebuilds one file).
set_source_files_properties(util/version.cpp PROPERTIES COMPILE_DEFINITIONS PACSTUDIO_VERSION="${PROJECT_VERSION}")
target_link_libraries(pacstudio_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::BULLET PkgConfig::EPOXY PkgConfig::EGL PkgConfig::URDFDOM assimp::assimp ${HACD_LIBRARY})
target_include_directories(pacstudio_core SYSTEM PRIVATE ${HACD_INCLUDE_DIR})
# Headers that name Bullet types (world.h's forward declarations are enough for most users).
target_include_directories(pacstudio_core SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
pacstudio_target_warnings(pacstudio_core)
