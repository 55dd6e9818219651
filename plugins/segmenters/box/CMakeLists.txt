crease_add_plugin(NAME box KIND segmenter SOURCES box_segmenter.cpp LIBRARIES crease::perception)
