crease_add_plugin(NAME synthetic_bin KIND source SOURCES synthetic_bin.cpp LIBRARIES crease::perception)
