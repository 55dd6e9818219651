crease_add_plugin(NAME nearest_to_camera KIND selector SOURCES nearest_to_camera.cpp LIBRARIES crease::perception)
target_include_directories(crease_selector_nearest_to_camera PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
