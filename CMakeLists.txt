cmake_minimum_required(VERSION 3.25)
project(slicegrasp VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Object-slicing grasp planner for underactuated grippers, in fixed memory")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SLICEGRASP_BUILD_TESTS "Build the doctest suites and register them with CTest" ON)
option(SLICEGRASP_BUILD_TOOLS "Build host_tools (the slicegrasp command line)" ON)
option(SLICEGRASP_BUILD_BENCHMARKS "Build the benchmark executables" ON)
option(SLICEGRASP_WERROR "Treat warnings as errors in slicegrasp's own code" ON)
set(SLICEGRASP_SANITIZE "" CACHE STRING "Sanitizers for every target: '', 'address', 'undefined' or 'address,undefined'")

if(CMAKE_CROSSCOMPILING)
  # Host-only parts (tools with assimp, tests that run on the host) are skipped.
  set(SLICEGRASP_BUILD_TOOLS OFF)
endif()

include(cmake/SlicegraspWarnings.cmake)
include(cmake/SlicegraspCan.cmake)
if(SLICEGRASP_SANITIZE)
  add_compile_options(-fsanitize=${SLICEGRASP_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SLICEGRASP_SANITIZE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(core)
include(GNUInstallDirs)
if(SLICEGRASP_BUILD_TESTS)
  enable_testing()  # before the CAN subdirectories: they register their no-heap checks
endif()
# The gripper on the bus (issue #6): protocol, HAL, node logic, SocketCAN and host drivers.
add_subdirectory(firmware_proto)
add_subdirectory(hal)

if(SLICEGRASP_BUILD_TOOLS)
  add_subdirectory(host_tools)
endif()
add_subdirectory(drivers)  # after host_tools: the mock loads objects with slicegrasp::hostio
if(SLICEGRASP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SLICEGRASP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# Installable package: find_package(slicegrasp) gives slicegrasp::core.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS slicegrasp_core EXPORT slicegraspTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY core/include/slicegrasp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT slicegraspTargets NAMESPACE slicegrasp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slicegrasp)
configure_package_config_file(cmake/slicegraspConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/slicegraspConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slicegrasp)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/slicegraspConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/slicegraspConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/slicegraspConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slicegrasp)
