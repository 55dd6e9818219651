crease_add_plugin(NAME grasp_waypoints KIND planner SOURCES grasp_waypoints.cpp
  LIBRARIES crease_control opencv_core opencv_imgproc opencv_imgcodecs)
