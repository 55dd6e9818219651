# The simulated world: Bullet soft-body scenes, the grasp judge and dataset IO. A plain shared
# library: the `picoflexx` source renders its scenes and the `grasp_judge` stage grasps in them,
# and both see the same scene cache because they link this one library.
find_package(Bullet REQUIRED)
add_library(crease_sim SHARED src/scene.cpp src/world.cpp src/motions.cpp src/judge.cpp src/truth.cpp src/scripted.cpp src/episode.cpp src/machine_solid.cpp)
add_library(crease::sim ALIAS crease_sim)
target_include_directories(crease_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${BULLET_INCLUDE_DIRS})
# Bullet's config lists relative paths; the Debian libraries are on the default search path.
target_link_libraries(crease_sim PUBLIC crease::core PRIVATE BulletSoftBody BulletDynamics BulletCollision LinearMath
  nlohmann_json::nlohmann_json)
set_target_properties(crease_sim PROPERTIES EXPORT_NAME sim)
install(TARGETS crease_sim EXPORT creaseTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# `crease sim` runs this (git-style subcommand dispatch), so the core CLI need not link Bullet.
add_executable(crease-sim app/sim_main.cpp)
target_link_libraries(crease-sim PRIVATE crease_sim crease_picoflexx crease_cloud_io crease::perception)
set_target_properties(crease-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS crease-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `crease judge`: judge any grasp on a saved scene; validate the judge on scripted grasps.
add_executable(crease-judge app/judge_main.cpp)
target_link_libraries(crease-judge PRIVATE crease_sim nlohmann_json::nlohmann_json)
set_target_properties(crease-judge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS crease-judge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `crease task`: a task descriptor (a small behaviour tree over the bin and machine pipelines)
# run in the simulated world, episode after episode (docs/09-load-a-machine.md).
add_executable(crease-task app/task_main.cpp)
target_link_libraries(crease-task PRIVATE crease_sim crease_picoflexx crease_cloud_io crease::perception crease::control yaml-cpp
  nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
set_target_properties(crease-task PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS crease-task RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
