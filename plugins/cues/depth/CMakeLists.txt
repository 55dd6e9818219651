crease_add_plugin(NAME depth KIND cue SOURCES depth.cpp LIBRARIES crease::perception)
