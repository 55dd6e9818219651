# ROS 1 (Noetic-era roscpp/rosbag, as Debian 12 ships them): the PicoFlexx driver's PointCloud2
# from bags or a live topic, the chosen grasp published as PoseStamped, and (robots/baxter_ros)
# the Baxter SDK topics. Built when the packages are present (CREASE_WITH_ROS1=AUTO, the
# default); ON makes their absence an error, OFF skips them. Debian ships no catkin-usable
# CMake configs for rosbag (rosbag_storage asks for pluginlib's .pc, which ROS 2's pluginlib
# lacks), so roscpp and the messages come from pkg-config and the bag libraries by name.
set(CREASE_WITH_ROS1 AUTO CACHE STRING "Build the ROS 1 plugins: AUTO (when found), ON, OFF")
set_property(CACHE CREASE_WITH_ROS1 PROPERTY STRINGS AUTO ON OFF)
set(CREASE_HAVE_ROS1 OFF CACHE INTERNAL "")
if(CREASE_WITH_ROS1 STREQUAL "OFF")
  return()
endif()
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(CREASE_ROSCPP QUIET IMPORTED_TARGET roscpp std_msgs sensor_msgs geometry_msgs)
endif()
find_library(CREASE_ROSBAG_LIB rosbag)
find_library(CREASE_ROSBAG_STORAGE_LIB rosbag_storage)
# rosbag's headers include pluginlib's, which include class_loader, rcutils, rcpputils and
# ament_index_cpp (ROS 2 packages, their headers one folder down in Debian).
set(CREASE_ROSBAG_INCLUDES "")
foreach(p pluginlib class_loader rcutils rcpputils ament_index_cpp)
  if(EXISTS "/usr/include/${p}/${p}")
    list(APPEND CREASE_ROSBAG_INCLUDES "/usr/include/${p}")
  else()
    set(CREASE_PLUGINLIB_MISSING ON)
  endif()
endforeach()
# The Baxter SDK's messages are generated from msg/ with gencpp (python3-gencpp), which needs the
# system Python (its genmsg module is a Debian package, not in a virtualenv's python).
find_program(CREASE_GENCPP gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
find_program(CREASE_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(missing "")
if(NOT CREASE_ROSCPP_FOUND)
  list(APPEND missing "roscpp/std_msgs/sensor_msgs/geometry_msgs (libroscpp-dev libsensor-msgs-dev libgeometry-msgs-dev)")
endif()
if(NOT CREASE_ROSBAG_LIB OR NOT CREASE_ROSBAG_STORAGE_LIB OR CREASE_PLUGINLIB_MISSING)
  list(APPEND missing "rosbag (librosbag-dev, with pluginlib-dev and its headers)")
endif()
if(NOT CREASE_GENCPP OR NOT CREASE_SYSTEM_PYTHON)
  list(APPEND missing "gencpp (python3-gencpp)")
endif()
if(missing)
  if(CREASE_WITH_ROS1 STREQUAL "ON")
    message(FATAL_ERROR "CREASE_WITH_ROS1=ON but missing: ${missing}")
  endif()
  message(STATUS "crease: ROS 1 plugins not built (missing: ${missing})")
  return()
endif()
message(STATUS "crease: ROS 1 plugins built (roscpp ${CREASE_ROSCPP_roscpp_VERSION})")
set(CREASE_HAVE_ROS1 ON CACHE INTERNAL "")

# Generated message headers: <build>/ros1_msgs/baxter_core_msgs/*.h
set(msg_out "${CMAKE_CURRENT_BINARY_DIR}/ros1_msgs")
set(msg_headers "")
foreach(m JointCommand EndEffectorCommand)
  set(src "${CMAKE_CURRENT_SOURCE_DIR}/msg/baxter_core_msgs/${m}.msg")
  set(hdr "${msg_out}/baxter_core_msgs/${m}.h")
  add_custom_command(OUTPUT "${hdr}"
    COMMAND "${CREASE_SYSTEM_PYTHON}" "${CREASE_GENCPP}" "${src}" -p baxter_core_msgs
            -o "${msg_out}/baxter_core_msgs" -e /usr/share/gencpp
    DEPENDS "${src}" COMMENT "gencpp baxter_core_msgs/${m}" VERBATIM)
  list(APPEND msg_headers "${hdr}")
endforeach()
add_custom_target(crease_ros1_msgs DEPENDS ${msg_headers})

# What every ROS plugin shares: the process's one node, PointCloud2 <-> Cloud, grasp messages.
add_library(crease_ros1 SHARED common/src/node.cpp common/src/conversions.cpp common/src/bag.cpp)
add_library(crease::ros1 ALIAS crease_ros1)
add_dependencies(crease_ros1 crease_ros1_msgs)
target_include_directories(crease_ros1 PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/common/include>
  $<BUILD_INTERFACE:${msg_out}> ${CREASE_ROSBAG_INCLUDES}
  PRIVATE ${PROJECT_SOURCE_DIR}/robots/picoflexx/include)
target_link_libraries(crease_ros1 PUBLIC crease::core PkgConfig::CREASE_ROSCPP ${CREASE_ROSBAG_LIB} ${CREASE_ROSBAG_STORAGE_LIB})
install(TARGETS crease_ros1 LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

crease_add_plugin(NAME rosbag KIND sensor SOURCES rosbag_source/rosbag_source.cpp LIBRARIES crease::ros1)
crease_add_plugin(NAME ros_topic KIND sensor SOURCES topic_source/topic_source.cpp LIBRARIES crease::ros1)
crease_add_plugin(NAME ros_grasp_publisher KIND stage SOURCES grasp_publisher/grasp_publisher.cpp LIBRARIES crease::ros1)

# `crease ros` (git-style): recordings into bags.
add_executable(crease-ros app/ros_main.cpp)
target_link_libraries(crease-ros PRIVATE crease::ros1 crease_cloud_io)
set_target_properties(crease-ros PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS crease-ros RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
