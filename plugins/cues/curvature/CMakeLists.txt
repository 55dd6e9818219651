crease_add_plugin(NAME curvature KIND cue SOURCES curvature.cpp LIBRARIES crease::perception)
