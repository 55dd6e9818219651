crease_add_plugin(NAME file KIND source SOURCES file_source.cpp cloud_io.cpp cloud_formats.cpp LIBRARIES ${PCL_LIBRARIES})
target_include_directories(crease_source_file PRIVATE ${PCL_INCLUDE_DIRS})
# The reader is also used directly by tests and the simulator's replay path.
add_library(crease_cloud_io SHARED cloud_io.cpp cloud_formats.cpp)
target_include_directories(crease_cloud_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(crease_cloud_io PUBLIC crease::core PRIVATE ${PCL_LIBRARIES})
install(TARGETS crease_cloud_io LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
