# The figures and reports: the studio's plots and overlays drawn with Dear
# ImGui's draw lists into an EGL context's framebuffer, saved as PNG, SVG and
# CSV. No GLFW and no window: the headless build (-DPACSTUDIO_BUILD_UI=OFF)
# has this library and not the studio. Debian's libimgui.a is static; of it
# only the core and the OpenGL3 backend are linked here.
add_library(pacstudio_figures plot.cpp curves.cpp sample_overlay.cpp figures.cpp report.cpp gl_texture.cpp)
add_library(pacstudio::figures ALIAS pacstudio_figures)
target_include_directories(pacstudio_figures PUBLIC ${PROJECT_SOURCE_DIR})
# Debian's libimgui.a needs stb and FreeType.
target_link_libraries(pacstudio_figures
  PUBLIC pacstudio::core pacstudio::learn PkgConfig::IMGUI
  PRIVATE pacstudio::datasets nlohmann_json::nlohmann_json PkgConfig::FREETYPE PkgConfig::EPOXY ${CMAKE_DL_LIBS})
pacstudio_target_warnings(pacstudio_figures)

if(PACSTUDIO_BUILD_UI)
  # The desktop studio: GLFW window, Dear ImGui panels, the viewport. Reads
  # snapshots of the core and sends it intents.
  add_library(pacstudio_ui studio.cpp window.cpp orbit_camera.cpp gizmo.cpp teleop_input.cpp recording_panel.cpp
                           dataset_panel.cpp prior_panel.cpp posterior_panel.cpp plan_panel.cpp background_job.cpp camera_panel.cpp
                           log_panel.cpp frame_loop.cpp
                           viewport_panel.cpp teleop_panel.cpp simulation_panel.cpp task_panel.cpp takeover_job.cpp)
  add_library(pacstudio::ui ALIAS pacstudio_ui)
  target_include_directories(pacstudio_ui PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(pacstudio_ui
    PUBLIC pacstudio::core pacstudio::learn pacstudio::figures
    PRIVATE pacstudio::datasets pacstudio::devices nlohmann_json::nlohmann_json glfw PkgConfig::IMGUI PkgConfig::FREETYPE
            PkgConfig::EPOXY ${CMAKE_DL_LIBS})
  pacstudio_target_warnings(pacstudio_ui)
endif()
