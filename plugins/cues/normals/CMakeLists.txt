crease_add_plugin(NAME normals KIND cue SOURCES normals.cpp LIBRARIES crease::perception)
