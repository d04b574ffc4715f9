find_package(GTest REQUIRED)
include(GoogleTest)

# Tests that need a real window run under Xvfb through this wrapper.
set(PACSTUDIO_XVFB_RUN "${CMAKE_CURRENT_SOURCE_DIR}/with_xvfb.sh")

# ctest's time limits are a safety net against a hang, never the measure of a
# test: each test waits for its own condition. A sanitizer build runs several
# times slower, and so gets several times the net.
if(PACSTUDIO_SANITIZE)
  set(PACSTUDIO_TEST_TIMEOUT_SCALE 4)
else()
  set(PACSTUDIO_TEST_TIMEOUT_SCALE 1)
endif()
math(EXPR PACSTUDIO_TEST_TIMEOUT "600 * ${PACSTUDIO_TEST_TIMEOUT_SCALE}")
math(EXPR PACSTUDIO_PIPELINE_TEST_TIMEOUT "1800 * ${PACSTUDIO_TEST_TIMEOUT_SCALE}")

# Under the sanitizers, the tests in a window keep Mesa's GLX driver loaded
# until exit. libGLX_mesa unloads swrast_dri.so when the window's display
# closes, and 112 bytes that the driver keeps through its own globals are
# then unreachable: LeakSanitizer reports them as a leak of "<unknown
# module>", which no suppression can name. Loaded to the end, they are
# reachable, as in every other run.
set(PACSTUDIO_XVFB_ENVIRONMENT "")
if(PACSTUDIO_SANITIZE)
  find_file(PACSTUDIO_MESA_DRI_DRIVER swrast_dri.so
            PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/dri /usr/lib/x86_64-linux-gnu/dri NO_DEFAULT_PATH)
  if(PACSTUDIO_MESA_DRI_DRIVER)
    set(PACSTUDIO_XVFB_ENVIRONMENT "PACSTUDIO_XVFB_PRELOAD=${PACSTUDIO_MESA_DRI_DRIVER}")
  endif()
endif()

# pacstudio_test(NAME SOURCES... [XVFB] [LIBS libs...]); its tests are labelled
# with NAME less "_tests" (core, datasets, devices, ...), for ctest -L.
function(pacstudio_test name)
  cmake_parse_arguments(T "XVFB" "" "SOURCES;LIBS" ${ARGN})
  string(REGEX REPLACE "_tests$" "" label "${name}")
  add_executable(${name} ${T_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp)
  pacstudio_executable_defaults(${name})
  target_link_libraries(${name} PRIVATE ${T_LIBS} pacstudio::core GTest::gtest)
  target_compile_definitions(${name} PRIVATE
    PACSTUDIO_TEST_ASSET_DIR="${PACSTUDIO_ASSET_DIR}"
    PACSTUDIO_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    PACSTUDIO_BINARY="$<TARGET_FILE:pacstudio>"
    PACSTUDIO_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
  pacstudio_target_warnings(${name})
  if(T_XVFB)
    set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR "${PACSTUDIO_XVFB_RUN}")
    # One label only: gtest_discover_tests flattens a list value ("ui;gui"
    # made LABELS ui and swallowed the TIMEOUT after it).
    set(props RESOURCE_LOCK xvfb LABELS ${label} TIMEOUT ${PACSTUDIO_TEST_TIMEOUT})
    if(PACSTUDIO_XVFB_ENVIRONMENT)
      list(APPEND props ENVIRONMENT "${PACSTUDIO_XVFB_ENVIRONMENT}")
    endif()
    # Listed from the sources, so that single tests can be given properties (below).
    gtest_add_tests(TARGET ${name} SOURCES ${T_SOURCES} TEST_LIST tests)
    set_tests_properties(${tests} PROPERTIES ${props})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${label}" TIMEOUT ${PACSTUDIO_TEST_TIMEOUT})
  endif()
endfunction()

pacstudio_test(core_tests
  SOURCES core/scene/camera_test.cpp core/scene/scene_test.cpp core/sim/world_test.cpp
          core/sim/sim_runner_test.cpp core/render/depth_test.cpp core/util/log_test.cpp core/util/progress_line_test.cpp core/util/thread_priority_test.cpp core/util/version_test.cpp
          core/robot/robot_test.cpp core/robot/arm_controller_test.cpp core/pacbayes/bounds_test.cpp core/pacbayes/nes_test.cpp core/pacbayes/estimator_test.cpp core/pacbayes/paired_test.cpp core/pacbayes/latent_share_test.cpp core/pacbayes/certificate_test.cpp core/pacbayes/plan_test.cpp
  LIBS pacstudio::core)
pacstudio_test(datasets_tests SOURCES datasets/image_io_test.cpp datasets/hdf5_dataset_test.cpp datasets/recording_test.cpp
  LIBS pacstudio::datasets PkgConfig::HDF5)
# The sanitizer build's datasets tests may start the regular build's binary
# (scripts/test --sanitize --only datasets, CI's case), so building them
# does not build the whole program with clang; scripts/test names pacstudio
# among its targets when the sanitizer build's binary is the one to use.
if(NOT PACSTUDIO_SANITIZE)
  add_dependencies(datasets_tests pacstudio)
endif()
pacstudio_test(task_tests SOURCES core/tasks/grasp_task_test.cpp core/tasks/push_task_test.cpp core/tasks/nav_task_test.cpp core/tasks/operator_test.cpp LIBS pacstudio::core pacstudio::datasets)
pacstudio_test(devices_tests SOURCES devices/keyboard_jog_test.cpp devices/spacemouse_test.cpp LIBS pacstudio::devices pacstudio::core)
pacstudio_test(app_tests SOURCES app/cli_test.cpp app/teleop_test.cpp LIBS pacstudio::datasets opencv_core opencv_videoio)
add_dependencies(app_tests pacstudio)
if(PACSTUDIO_BUILD_UI)
  pacstudio_test(ui_tests XVFB
    SOURCES ui/window_depth_test.cpp ui/studio_test.cpp ui/gizmo_test.cpp ui/plot_test.cpp ui/redraw_key_test.cpp ui/drawn_frame_test.cpp
    LIBS pacstudio::ui pacstudio::datasets opencv_core opencv_imgcodecs PkgConfig::IMGUI)
  add_dependencies(ui_tests pacstudio)
  target_link_libraries(ui_tests PRIVATE glfw)
  # These wait for the studio's background jobs, which run at nice 19 under
  # the GUI as they do for a user: beside another test they got what it
  # left, next to nothing (the kill test took 68 s alone and 321 s beside the
  # nav fit). Alone, both cores are the studio's.
  set_tests_properties(StudioTest.AStudioKilledWhileItRecordsTrainsAndFineTunesLosesNothingItSaved
                       StudioTest.HardEnvironmentFinderOpensTheHardestWithTheSameCounts
                       StudioTest.ThePriorSectionsEvaluationIsTheRolloutVerbs
                       PROPERTIES PROCESSORS 2)
endif()
pacstudio_test(learn_tests SOURCES learn/prior_test.cpp learn/rollout_pool_test.cpp learn/posterior_test.cpp learn/takeover_test.cpp LIBS pacstudio::learn pacstudio::datasets)
add_dependencies(learn_tests pacstudio)
# The headless pipeline end to end and the MPI runs (minutes): their own executable for their own time limit.
add_executable(pipeline_tests app/pipeline_test.cpp app/mpi_test.cpp)
pacstudio_executable_defaults(pipeline_tests)
target_link_libraries(pipeline_tests PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs GTest::gtest GTest::gtest_main)
target_include_directories(pipeline_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(pipeline_tests PRIVATE PACSTUDIO_BINARY="$<TARGET_FILE:pacstudio>" PACSTUDIO_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
pacstudio_target_warnings(pipeline_tests)
add_dependencies(pipeline_tests pacstudio)
# Each uses both cores (rollout pools, torch): none runs beside another test, which it would starve (a nav training test timed out beside one).
set(pipeline_props TIMEOUT ${PACSTUDIO_PIPELINE_TEST_TIMEOUT} LABELS pipeline PROCESSORS 2)
if(PACSTUDIO_SANITIZE)
  # The MPI ranks keep OpenMPI's plugins loaded to the end (the file says why).
  add_library(pacstudio_keep_loaded SHARED sanitizers/keep_loaded.cpp)
  # Not instrumented: mpirun, which is not, loads it too.
  set_target_properties(pacstudio_keep_loaded PROPERTIES COMPILE_OPTIONS "" LINK_OPTIONS ""
                        LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  add_dependencies(pipeline_tests pacstudio_keep_loaded)
  list(APPEND pipeline_props ENVIRONMENT "PACSTUDIO_MPI_PRELOAD=${CMAKE_CURRENT_BINARY_DIR}/libpacstudio_keep_loaded.so")
endif()
# Listed from the sources (not discovered at build time), so that the tests
# below can be named: the smoke run of every task is a fixture, and the tests
# that compare with it or start from its folders (a kill in every stage, a
# stage redone, the MPI pipeline) read it instead of running those stages
# again; ctest runs it first when one of them is asked for alone.
gtest_add_tests(TARGET pipeline_tests SOURCES app/pipeline_test.cpp app/mpi_test.cpp TEST_LIST pipeline_test_list)
set_tests_properties(${pipeline_test_list} PROPERTIES ${pipeline_props})
set_tests_properties(PipelineTest.SmokeRunOfAllTasksWritesAWellFormedReportWithValidBounds PROPERTIES FIXTURES_SETUP pipeline_smoke)
set_tests_properties(PipelineTest.RunKilledInEveryStageResumesToTheUninterruptedNumbers
                     PipelineTest.RedoesAStageWhoseOutputWasDeletedAndTheStagesAfterIt
                     MpiTest.TwoRankPipelineGivesTheSingleProcessResults
                     PROPERTIES FIXTURES_REQUIRED pipeline_smoke)

# The layering rules on the sources: no task name compared outside core/tasks/,
# core/learn free of datasets/ (docs/ARCHITECTURE.md).
add_test(NAME Layering.TaskNamesStayInTasksAndLearnSkipsDatasets COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/layering.sh" "${CMAKE_SOURCE_DIR}")
set_tests_properties(Layering.TaskNamesStayInTasksAndLearnSkipsDatasets PROPERTIES LABELS core TIMEOUT 60)

# The installed binary runs from its prefix, found its assets there, and names no build folder (docs/INSTALL.md).
add_test(NAME Install.TheInstalledBinaryRunsFromItsPrefix
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/install.sh" "${CMAKE_COMMAND}" "${CMAKE_BINARY_DIR}" "${PROJECT_VERSION}")
set_tests_properties(Install.TheInstalledBinaryRunsFromItsPrefix PROPERTIES LABELS app TIMEOUT 600)

# The headless build's executable (-DPACSTUDIO_BUILD_UI=OFF's pacstudio, built here beside the studio's): no GLFW, its verbs and figures through EGL.
if(TARGET pacstudio_headless)
  add_test(NAME Headless.TheBuildWithoutTheStudioRunsItsVerbs COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/headless.sh" "$<TARGET_FILE:pacstudio_headless>")
  set_tests_properties(Headless.TheBuildWithoutTheStudioRunsItsVerbs PROPERTIES LABELS app TIMEOUT 600)
endif()
