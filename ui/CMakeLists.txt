# The desktop studio: GLFW window, Dear ImGui panels, the viewport. Reads
# snapshots of the core and sends it intents.
add_library(pacstudio_ui studio.cpp plot.cpp curves.cpp sample_overlay.cpp figures.cpp report.cpp window.cpp orbit_camera.cpp gl_texture.cpp gizmo.cpp teleop_input.cpp recording_panel.cpp dataset_panel.cpp prior_panel.cpp posterior_panel.cpp plan_panel.cpp background_job.cpp camera_panel.cpp log_panel.cpp frame_loop.cpp)
add_library(pacstudio::ui ALIAS pacstudio_ui)
target_include_directories(pacstudio_ui PUBLIC ${PROJECT_SOURCE_DIR})
# Debian's libimgui.a holds the GLFW and OpenGL3 backends; it needs stb and FreeType.
target_link_libraries(pacstudio_ui
  PUBLIC pacstudio::core pacstudio::learn
  PRIVATE pacstudio::datasets pacstudio::devices nlohmann_json::nlohmann_json glfw PkgConfig::IMGUI PkgConfig::FREETYPE
          PkgConfig::EPOXY ${CMAKE_DL_LIBS})
pacstudio_target_warnings(pacstudio_ui)
