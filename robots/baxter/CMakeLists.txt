# Baxter: the robot description, copied where the build tree and the install look for it.
configure_file(baxter.yaml ${PROJECT_BINARY_DIR}/share/crease/robots/baxter/baxter.yaml COPYONLY)
install(FILES baxter.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/crease/robots/baxter)
# The `baxter` robot plugin: the description above, the observation pose, hand-eye and lift.
crease_add_plugin(NAME baxter KIND robot SOURCES baxter_robot.cpp)
