# pmd PicoFlexx: the sensor model (a library) and the `picoflexx` source plugin, which renders
# simulated scenes through the model or replays recorded PCD sequences.
add_library(crease_picoflexx SHARED src/sensor.cpp src/simulated.cpp)
add_library(crease::picoflexx ALIAS crease_picoflexx)
target_include_directories(crease_picoflexx PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(crease_picoflexx PUBLIC crease::core crease::sim PRIVATE opencv_core opencv_calib3d)
set_target_properties(crease_picoflexx PROPERTIES EXPORT_NAME picoflexx)
install(TARGETS crease_picoflexx EXPORT creaseTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

crease_add_plugin(NAME picoflexx KIND sensor SOURCES src/picoflexx_source.cpp
  LIBRARIES crease_picoflexx crease_sim crease_cloud_io)
