crease_add_plugin(NAME surface_statistics KIND judge SOURCES surface_statistics.cpp LIBRARIES crease::perception)
