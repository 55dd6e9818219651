# The washing-machine model, its registration and the difference map (a library shared by the
# `drum_registration` plugin, the `crease model` tool and the tests), the plugin, and the tool.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
add_library(crease_machine SHARED src/model.cpp src/registration.cpp)
add_library(crease::machine ALIAS crease_machine)
target_include_directories(crease_machine PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${PCL_INCLUDE_DIRS} ${NANOFLANN_INCLUDE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(crease_machine PUBLIC crease::core PRIVATE crease_cloud_io yaml-cpp opencv_core opencv_imgproc
  pcl_common pcl_filters pcl_features pcl_registration pcl_search pcl_kdtree pcl_segmentation pcl_sample_consensus)
set_target_properties(crease_machine PROPERTIES EXPORT_NAME machine)
install(TARGETS crease_machine LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

crease_add_plugin(NAME drum_registration KIND segmenter SOURCES drum_registration.cpp
  LIBRARIES crease_machine crease::perception)

# `crease model` runs this (git-style, like `crease sim`); it reads simulated truth, so it links the simulator.
add_executable(crease-model app/model_main.cpp)
target_link_libraries(crease-model PRIVATE crease_machine crease_sim crease_cloud_io)
set_target_properties(crease-model PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS crease-model RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The simulated machine's model, built with crease itself: 16 captures of the empty machine from
# the varied observation pose (seeds 1000-1015) and 8 from 20 cm lower (1016-1023), which see the
# panel under the door ring's lower lip that the door pose never sees (the door step's look under
# the lip looks from there); seeds never used by tests or benchmarks; fused and carved.
set(model_dir "${PROJECT_BINARY_DIR}/share/crease/models/sim_machine")
add_custom_command(OUTPUT "${model_dir}/sim_machine.pcd" "${model_dir}/sim_machine.yaml"
  COMMAND ${CMAKE_COMMAND} -E rm -rf "${PROJECT_BINARY_DIR}/sim_machine_captures"
  COMMAND crease-sim --scene drum_empty --seed 1000 --count 16 --binary --output "${PROJECT_BINARY_DIR}/sim_machine_captures" > /dev/null
  COMMAND crease-sim --scene drum_empty --seed 1016 --count 8 --lower 0.2 --binary --output "${PROJECT_BINARY_DIR}/sim_machine_captures" > /dev/null
  COMMAND crease-model --output "${model_dir}/sim_machine.pcd" "${PROJECT_BINARY_DIR}/sim_machine_captures"
  DEPENDS crease-sim crease-model
  COMMENT "Building the simulated washing-machine model (crease sim + crease model)")
add_custom_target(crease_sim_machine_model ALL DEPENDS "${model_dir}/sim_machine.pcd")
install(DIRECTORY "${model_dir}" DESTINATION "${CMAKE_INSTALL_DATADIR}/crease/models")
