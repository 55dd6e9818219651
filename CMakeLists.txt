cmake_minimum_required(VERSION 3.16)
# C is enabled because PCL's VTK dependency asks for MPI::MPI_C (see shared build notes).
project(crease VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CREASE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CREASE_NATIVE "Optimise for this machine's CPU (-march=native); off for portable builds" OFF)
if(CREASE_NATIVE)
  add_compile_options(-march=native)
endif()
# AddressSanitizer + UBSan (scripts/sanitize.sh). Eigen must be told that malloc is aligned, or
# it picks another allocator than the packaged PCL and ASan reports a bad free when PCL's
# supervoxel objects are destroyed.
option(CREASE_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# libFuzzer harnesses (tests/fuzz; clang only); every crease library is built with coverage
# instrumentation for them, and with the sanitizers.
option(CREASE_FUZZ "Build the libFuzzer harnesses (clang)" OFF)
if(CREASE_SANITIZE OR CREASE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(CREASE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CREASE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)
set(CREASE_PLUGIN_SUBDIR "${CMAKE_INSTALL_LIBDIR}/crease/plugins")
# Build tree mirrors the install tree so the runtime finds plugins relative to the executable.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CREASE_PLUGIN_OUTPUT_DIR "${PROJECT_BINARY_DIR}/${CREASE_PLUGIN_SUBDIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.70 REQUIRED COMPONENTS filesystem)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(PCL 1.12 REQUIRED COMPONENTS common io search kdtree features segmentation sample_consensus octree filters registration)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(CreasePlugin)

add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(robots)
add_subdirectory(pipelines)

if(CREASE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Package config so external plugins build against an installed crease (docs/02-write-a-plugin.md).
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/creaseConfig.cmake.in
  "${PROJECT_BINARY_DIR}/creaseConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/crease")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/creaseConfigVersion.cmake"
  COMPATIBILITY ExactVersion)   # the plugin ABI is only stable within one version
install(EXPORT creaseTargets NAMESPACE crease:: DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/crease")
install(FILES "${PROJECT_BINARY_DIR}/creaseConfig.cmake" "${PROJECT_BINARY_DIR}/creaseConfigVersion.cmake"
  cmake/CreasePlugin.cmake DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/crease")
install(DIRECTORY pipelines/ DESTINATION "${CMAKE_INSTALL_DATADIR}/crease/pipelines" FILES_MATCHING PATTERN "*.yaml")
