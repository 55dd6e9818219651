crease_add_plugin(NAME bin KIND segmenter SOURCES bin_segmenter.cpp LIBRARIES crease::perception ${PCL_LIBRARIES})
target_include_directories(crease_segmenter_bin PRIVATE ${PCL_INCLUDE_DIRS})
