# The task-priority controller (iCAT) and the damped-least-squares baseline.
add_library(crease_control SHARED src/task_priority.cpp src/waypoints.cpp)
add_library(crease::control ALIAS crease_control)
target_include_directories(crease_control PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(crease_control PUBLIC crease::robot PRIVATE yaml-cpp)
set_target_properties(crease_control PROPERTIES EXPORT_NAME control)
install(TARGETS crease_control EXPORT creaseTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
