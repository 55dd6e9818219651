crease_add_plugin(NAME wrinkledness KIND cue SOURCES wrinkledness.cpp LIBRARIES crease::perception)
