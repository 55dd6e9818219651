# Arm kinematics from crease's robot descriptions, the driver interface, the simulated arm.
add_library(crease_robot SHARED src/arm.cpp)
add_library(crease::robot ALIAS crease_robot)
target_include_directories(crease_robot PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(crease_robot PUBLIC crease::core PRIVATE yaml-cpp)
target_compile_definitions(crease_robot PRIVATE CREASE_INSTALL_ROBOT_DIR="${CMAKE_INSTALL_FULL_DATADIR}/crease/robots")
set_target_properties(crease_robot PROPERTIES EXPORT_NAME robot)
install(TARGETS crease_robot EXPORT creaseTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
