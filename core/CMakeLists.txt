configure_file(version.hpp.in "${PROJECT_BINARY_DIR}/generated/crease/version.hpp" @ONLY)

add_library(crease_core SHARED
  src/error.cpp src/types.cpp src/params.cpp src/frame.cpp src/plugin.cpp src/registry.cpp
  src/pipeline.cpp src/yaml.cpp src/result.cpp src/reference.cpp src/stats.cpp src/processes.cpp
  src/arm.cpp src/hardware.cpp)
add_library(crease::core ALIAS crease_core)
# Arm kinematics, the driver interface and the robot plugin interface live in core: a robot is a
# plugin kind, so the runtime itself hands the arm to the stages that need it.
add_library(crease::robot ALIAS crease_core)
target_compile_definitions(crease_core PRIVATE CREASE_INSTALL_ROBOT_DIR="${CMAKE_INSTALL_FULL_DATADIR}/crease/robots")
set_target_properties(crease_core PROPERTIES OUTPUT_NAME crease_core EXPORT_NAME core
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(crease_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(crease_core PUBLIC cxx_std_17)
target_link_libraries(crease_core
  PUBLIC Eigen3::Eigen Boost::boost Boost::filesystem ${CMAKE_DL_LIBS}
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp)

add_executable(crease app/main.cpp app/bench.cpp app/suite.cpp)
target_link_libraries(crease PRIVATE crease_core yaml-cpp nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(crease PRIVATE ${OpenCV_INCLUDE_DIRS})

install(TARGETS crease_core EXPORT creaseTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS crease RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/crease DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES "${PROJECT_BINARY_DIR}/generated/crease/version.hpp" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/crease)
