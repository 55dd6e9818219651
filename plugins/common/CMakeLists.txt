# Code shared by the perception plugins (debug pictures, organised-image helpers, surface
# estimates, PLY output, the procedural scene). A plain shared library the plugins link; no
# plugin object crosses it.
add_library(crease_perception SHARED src/debug_image.cpp src/organized.cpp src/ply.cpp
  src/synthetic_scene.cpp src/surface.cpp)
add_library(crease::perception ALIAS crease_perception)
target_include_directories(crease_perception PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> ${OpenCV_INCLUDE_DIRS}
  PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(crease_perception PUBLIC crease::core opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE pcl_common pcl_features)
set_target_properties(crease_perception PROPERTIES EXPORT_NAME perception)
install(TARGETS crease_perception EXPORT creaseTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
