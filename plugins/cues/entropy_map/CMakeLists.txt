crease_add_plugin(NAME entropy_map KIND cue SOURCES entropy_map.cpp LIBRARIES crease::perception)
