crease_add_plugin(NAME farthest_from_border KIND selector SOURCES farthest_from_border.cpp LIBRARIES crease::perception)
target_include_directories(crease_selector_farthest_from_border PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
