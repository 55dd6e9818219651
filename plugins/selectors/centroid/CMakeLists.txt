crease_add_plugin(NAME centroid KIND selector SOURCES centroid.cpp LIBRARIES crease::perception)
target_include_directories(crease_selector_centroid PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
