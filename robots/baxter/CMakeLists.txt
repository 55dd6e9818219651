# Baxter: the robot description, copied where the build tree and the install look for it.
configure_file(baxter.yaml ${PROJECT_BINARY_DIR}/share/crease/robots/baxter/baxter.yaml COPYONLY)
install(FILES baxter.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/crease/robots/baxter)
