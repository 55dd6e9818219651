find_package(GTest REQUIRED)
include(GoogleTest)

# Test plugins live in their own folder with their manifests, so they never show up in the
# real search path. The ABI-mismatch fixture is the probe built with a different tag.
set(TEST_PLUGIN_DIR "${PROJECT_BINARY_DIR}/test_plugins")
function(crease_test_plugin target name kind src)
  add_library(${target} MODULE ${src})
  target_link_libraries(${target} PRIVATE crease::core)
  set_target_properties(${target} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY "${TEST_PLUGIN_DIR}" PREFIX "lib")
  if(name)
    file(WRITE "${TEST_PLUGIN_DIR}/${name}.plugin.yaml" "name: ${name}\nkind: ${kind}\nlibrary: lib${target}.so\n")
  endif()
endfunction()
crease_test_plugin(crease_test_probe probe stage fixtures/plugins/probe_stage.cpp)
crease_test_plugin(crease_test_probe_source probe_source source fixtures/plugins/probe_source.cpp)
crease_test_plugin(crease_test_plane_maker plane_maker stage fixtures/plugins/plane_maker.cpp)
crease_test_plugin(crease_test_unreachable_first unreachable_first selector fixtures/plugins/unreachable_first.cpp)
crease_test_plugin(crease_test_no_entry "" "" fixtures/plugins/no_entry.cpp)
crease_test_plugin(crease_test_bad_abi "" "" fixtures/plugins/probe_stage.cpp)
target_compile_definitions(crease_test_bad_abi PRIVATE "CREASE_ABI_TAG_OVERRIDE=\"crease-0.0.0|other-compiler\"")

add_executable(crease_core_tests core/test_params.cpp core/test_frame.cpp core/test_registry.cpp
  core/test_pipeline.cpp core/test_types.cpp core/test_stats.cpp core/test_yaml.cpp)
target_link_libraries(crease_core_tests PRIVATE crease::core yaml-cpp GTest::gtest_main)
add_dependencies(crease_core_tests crease_test_probe crease_test_probe_source crease_test_plane_maker
  crease_test_no_entry crease_test_bad_abi)
target_compile_definitions(crease_core_tests PRIVATE
  CREASE_TEST_PLUGIN_DIR="${TEST_PLUGIN_DIR}"
  CREASE_TEST_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
gtest_discover_tests(crease_core_tests DISCOVERY_TIMEOUT 60)

add_executable(crease_plugin_tests plugins/test_wrinkle_path.cpp plugins/test_perception.cpp plugins/test_cloud_io.cpp)
target_link_libraries(crease_plugin_tests PRIVATE crease::core crease::perception crease_wrinkle_path crease_cloud_io GTest::gtest_main pcl_common pcl_features pcl_io)
target_include_directories(crease_plugin_tests PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(crease_plugin_tests PRIVATE
  CREASE_PLUGIN_DIR="${CREASE_PLUGIN_OUTPUT_DIR}"
  CREASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(crease_plugin_tests crease)
gtest_discover_tests(crease_plugin_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

add_executable(crease_cli_tests cli/test_cli.cpp)
target_link_libraries(crease_cli_tests PRIVATE crease::core GTest::gtest_main)
target_compile_definitions(crease_cli_tests PRIVATE
  CREASE_EXE="$<TARGET_FILE:crease>"
  CREASE_BUILD_DIR="${PROJECT_BINARY_DIR}"
  CREASE_CMAKE="${CMAKE_COMMAND}"
  CREASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CREASE_TEST_PLUGIN_DIR="${TEST_PLUGIN_DIR}"
  CREASE_TEST_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
add_dependencies(crease_cli_tests crease crease-sim crease-judge crease-task crease_test_probe crease_test_probe_source
  crease_test_unreachable_first)
gtest_discover_tests(crease_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1500)

# The strict cloud readers (mirror plugins/sources/file); light enough for the sanitized build.
add_executable(crease_format_tests plugins/test_cloud_formats.cpp)
target_link_libraries(crease_format_tests PRIVATE crease_cloud_io GTest::gtest_main pcl_common pcl_io)
target_include_directories(crease_format_tests PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(crease_format_tests PRIVATE CREASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(crease_format_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Issue #10 through the executable, with the file source and the test plugins only.
add_executable(crease_reliability_tests cli/test_reliability.cpp)
target_link_libraries(crease_reliability_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(crease_reliability_tests PRIVATE
  CREASE_EXE="$<TARGET_FILE:crease>"
  CREASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CREASE_TEST_PLUGIN_DIR="${TEST_PLUGIN_DIR}"
  CREASE_TEST_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
add_dependencies(crease_reliability_tests crease crease_source_file crease_test_probe crease_test_probe_source crease_test_plane_maker)
gtest_discover_tests(crease_reliability_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The simulated world and the PicoFlexx model (tests mirror plugins/sim and robots/picoflexx).
add_executable(crease_sim_tests plugins/test_sim.cpp plugins/test_episode.cpp robots/test_picoflexx.cpp)
target_link_libraries(crease_sim_tests PRIVATE crease::core crease_sim crease_picoflexx GTest::gtest_main)
gtest_discover_tests(crease_sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# Robot kinematics and the task-priority controller (mirror robots/ and plugins/planners/).
add_executable(crease_robot_tests robots/test_baxter.cpp plugins/test_task_priority.cpp)
target_link_libraries(crease_robot_tests PRIVATE crease::core crease_control GTest::gtest_main)
target_compile_definitions(crease_robot_tests PRIVATE CREASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(crease_robot_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# The recovery task's registration and difference map (mirror plugins/segmenters/drum_registration).
add_executable(crease_recovery_tests plugins/test_drum_registration.cpp)
target_link_libraries(crease_recovery_tests PRIVATE crease::core crease_machine crease_sim crease_picoflexx crease_cloud_io GTest::gtest_main)
target_compile_definitions(crease_recovery_tests PRIVATE CREASE_BUILD_DIR="${PROJECT_BINARY_DIR}"
  CREASE_PLUGIN_DIR="${CREASE_PLUGIN_OUTPUT_DIR}" CREASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The selectors' shared header-only checks (common/ring_check.hpp) are tested on their own too.
target_include_directories(crease_recovery_tests PRIVATE ${PROJECT_SOURCE_DIR}/plugins/selectors)
add_dependencies(crease_recovery_tests crease_sim_machine_model crease)
gtest_discover_tests(crease_recovery_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# Per-stage micro-benchmarks (Google Benchmark; libbenchmark-dev). Built when the package is
# present; not a test: it reports speed and asserts nothing.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(crease_stage_benchmarks benchmarks/stage_benchmarks.cpp)
  target_link_libraries(crease_stage_benchmarks PRIVATE crease::core benchmark::benchmark)
  target_compile_definitions(crease_stage_benchmarks PRIVATE CREASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(crease_stage_benchmarks crease)
endif()

# libFuzzer harnesses, their seed corpora and the regression corpus (tests/fuzz/README.md).
if(CREASE_FUZZ)
  add_subdirectory(fuzz)
endif()

# ROS 1 (mirror plugins/ros1 and robots/baxter_ros): a master per test process, bags written
# from recordings, a fake Baxter node checking the driver's commands. Only when ROS 1 is built.
if(CREASE_HAVE_ROS1)
  add_executable(crease_fake_baxter ros1/fake_baxter.cpp)
  target_link_libraries(crease_fake_baxter PRIVATE crease::ros1 nlohmann_json::nlohmann_json)
  add_executable(crease_ros1_tests ros1/test_ros1.cpp)
  target_link_libraries(crease_ros1_tests PRIVATE crease::ros1 crease_cloud_io nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(crease_ros1_tests PRIVATE
    CREASE_EXE="$<TARGET_FILE:crease>"
    CREASE_FAKE_BAXTER="$<TARGET_FILE:crease_fake_baxter>"
    CREASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CREASE_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
  add_dependencies(crease_ros1_tests crease crease-sim crease_fake_baxter crease_sensor_rosbag crease_sensor_ros_topic
    crease_stage_ros_grasp_publisher crease_robot_baxter_ros)
  gtest_discover_tests(crease_ros1_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()
