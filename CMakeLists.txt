cmake_minimum_required(VERSION 3.16)
project(medskel VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MEDSKEL_BUILD_TOOLS "Build the command-line tools" ON)
option(MEDSKEL_BUILD_TESTS "Build the gtest suite" ON)
option(MEDSKEL_BUILD_BENCH "Build the benchmark tools (needs CGAL, libcgal-dev)" OFF)
option(MEDSKEL_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(MEDSKEL_SANITIZE)
  # float-cast-overflow is not part of -fsanitize=undefined; no recovery: the first report fails.
  # EIGEN_MALLOC_ALREADY_ALIGNED: under ASan Eigen switches to its own aligned allocator (it
  # does not trust ASan's malloc), while the system's PCL libraries use plain malloc; a point
  # cloud that pcl::VoxelGrid (in libpcl_filters) fills and medskel frees would then be freed
  # with the wrong routine. glibc's and ASan's malloc both align to 16 bytes, which is all
  # Eigen needs here.
  set(MEDSKEL_SANITIZE_FLAGS "-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer -g1 -DEIGEN_MALLOC_ALREADY_ALIGNED=1")
  string(APPEND CMAKE_CXX_FLAGS " ${MEDSKEL_SANITIZE_FLAGS}")
  string(APPEND CMAKE_EXE_LINKER_FLAGS " ${MEDSKEL_SANITIZE_FLAGS}")
  string(APPEND CMAKE_SHARED_LINKER_FLAGS " ${MEDSKEL_SANITIZE_FLAGS}")
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Only the components we use: PCL's io would drag VTK's configuration into every configure.
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search)
# PCL's io, filters, features and surface libraries are linked by name: their CMake components
# would look for all of VTK (and MPI), which medskel does not use; their headers need neither.
foreach(lib io filters features surface octree sample_consensus)
  find_library(MEDSKEL_PCL_${lib} pcl_${lib} REQUIRED)
endforeach()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# FLANN's headers (queried directly by medskel::common) reference LZ4 in its index serialisation.
find_library(MEDSKEL_LZ4_LIBRARY NAMES lz4 REQUIRED)

include(GNUInstallDirs)
include(cmake/MedskelModule.cmake)

add_subdirectory(modules/common)
add_subdirectory(modules/io)
add_subdirectory(modules/cloud)
add_subdirectory(modules/medial)
add_subdirectory(modules/geodesic)
add_subdirectory(modules/surface_skeleton)
add_subdirectory(modules/curve_skeleton)
add_subdirectory(modules/pipeline)
add_subdirectory(modules/config)
add_subdirectory(modules/render)
add_subdirectory(modules/app)

if(MEDSKEL_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(MEDSKEL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MEDSKEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/medskelConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/medskelConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/medskel)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/medskelConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT medskelTargets NAMESPACE medskel:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/medskel)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/medskelConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/medskelConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/medskel)
