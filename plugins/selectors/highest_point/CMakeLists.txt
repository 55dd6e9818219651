crease_add_plugin(NAME highest_point KIND selector SOURCES highest_point.cpp LIBRARIES crease::perception)
target_include_directories(crease_selector_highest_point PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
