# Built only with -DCREASE_FUZZ=ON (clang). scripts/sanitize.sh builds these, makes the seeds,
# runs each harness for a bounded time and replays tests/fuzz/regressions/<harness>/.
function(crease_fuzzer name src)
  add_executable(crease_fuzz_${name} ${src})
  target_link_options(crease_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(crease_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(crease_fuzz_${name} PRIVATE ${ARGN})
endfunction()
crease_fuzzer(pcd fuzz_cloud.cpp crease_cloud_io)
target_compile_definitions(crease_fuzz_pcd PRIVATE CREASE_FUZZ_FORMAT="pcd")
crease_fuzzer(ply fuzz_cloud.cpp crease_cloud_io)
target_compile_definitions(crease_fuzz_ply PRIVATE CREASE_FUZZ_FORMAT="ply")
crease_fuzzer(descriptor fuzz_descriptor.cpp crease::core)
target_compile_definitions(crease_fuzz_descriptor PRIVATE CREASE_TEST_PLUGIN_DIR="${TEST_PLUGIN_DIR}")
add_dependencies(crease_fuzz_descriptor crease_test_probe crease_test_probe_source crease_test_plane_maker)
crease_fuzzer(robot fuzz_robot.cpp crease_control)
target_compile_definitions(crease_fuzz_robot PRIVATE CREASE_FUZZ_WHAT="robot")
crease_fuzzer(controller fuzz_robot.cpp crease_control)
target_compile_definitions(crease_fuzz_controller PRIVATE CREASE_FUZZ_WHAT="controller")

add_executable(crease_fuzz_seeds make_seeds.cpp)
target_include_directories(crease_fuzz_seeds PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(crease_fuzz_seeds PRIVATE ${PCL_LIBRARIES})
target_compile_definitions(crease_fuzz_seeds PRIVATE CREASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Replaying the regression corpus is a test of the sanitized build: every kept input once.
foreach(h pcd ply descriptor robot controller)
  add_test(NAME FuzzRegressions.${h}
    COMMAND crease_fuzz_${h} -runs=0 "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h}")
  set_tests_properties(FuzzRegressions.${h} PROPERTIES LABELS sanitized)
endforeach()
