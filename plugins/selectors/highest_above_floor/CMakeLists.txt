crease_add_plugin(NAME highest_above_floor KIND selector SOURCES highest_above_floor.cpp LIBRARIES crease::perception)
target_include_directories(crease_selector_highest_above_floor PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
