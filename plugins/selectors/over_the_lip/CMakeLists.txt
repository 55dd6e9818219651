crease_add_plugin(NAME over_the_lip KIND selector SOURCES over_the_lip.cpp LIBRARIES crease::perception)
target_include_directories(crease_selector_over_the_lip PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
