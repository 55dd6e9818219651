crease_add_plugin(NAME convexity KIND cue SOURCES convexity.cpp LIBRARIES crease::perception)
