# The graph/path/spline logic without PCL, linked by the unit tests too.
add_library(crease_wrinkle_path SHARED wrinkle_path.cpp)
target_include_directories(crease_wrinkle_path PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(crease_wrinkle_path PUBLIC crease::core)

crease_add_plugin(NAME supervoxel_spline KIND path SOURCES supervoxel_spline.cpp LIBRARIES crease::perception crease_wrinkle_path ${PCL_LIBRARIES})
target_include_directories(crease_path_supervoxel_spline PRIVATE ${PCL_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
install(TARGETS crease_wrinkle_path LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
