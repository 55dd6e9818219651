crease_add_plugin(NAME spline_frames KIND pose SOURCES spline_frames.cpp LIBRARIES crease::perception crease_wrinkle_path)
