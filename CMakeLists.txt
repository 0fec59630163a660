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
set(SLICEGRASP_SANITIZE "" CACHE STRING "Sanitizers for every target, as for -fsanitize= (the sanitize preset: 'address,undefined,float-cast-overflow')")
set(SLICEGRASP_ONBOARD AUTO CACHE STRING
    "Build the Cortex-M on-board images (firmware/) and run them under QEMU in CTest: AUTO (when arm-none-eabi-g++ and qemu-system-arm are found), ON or OFF")
option(SLICEGRASP_REAL_FLOAT "Real = float in the core (single-precision FPUs such as the Cortex-M4F)" OFF)

if(CMAKE_CROSSCOMPILING)
  # Host-only parts (tools with assimp, tests that run on the host) are skipped.
  set(SLICEGRASP_BUILD_TOOLS OFF)
endif()
# Real = float on a host (the float preset: the core's suites in single
# precision, as the Cortex-M4F runs them): the core, the tests and the
# benchmarks build; the host tools do not. They load meshes and clouds into
# double arrays that the core reads in place (no copy of the user's cloud), so
# they need Real = double, and so do the tests that run them. (A cross build
# has no host tools already: see above.)
if(SLICEGRASP_REAL_FLOAT AND SLICEGRASP_BUILD_TOOLS)
  message(STATUS "slicegrasp: SLICEGRASP_REAL_FLOAT=ON on a host: host_tools need Real = double; skipped")
  set(SLICEGRASP_BUILD_TOOLS OFF)
endif()
# Bare metal (toolchains/cortex-m*.cmake): no OS to run tests or benchmarks on;
# the on-board images under firmware/ are built instead.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(SLICEGRASP_BUILD_TESTS OFF)
  set(SLICEGRASP_BUILD_BENCHMARKS OFF)
  set(SLICEGRASP_BARE_METAL ON)
else()
  set(SLICEGRASP_BARE_METAL OFF)
endif()

# Capacities that size the core's public types (config.hpp, plan.hpp). A board
# keeps only what it uses: the default 8-edge cones and a best-4 list.
if(SLICEGRASP_BARE_METAL)
  set(_edges 8)
  set(_best 4)
else()
  set(_edges 32)
  set(_best 16)
endif()
set(SLICEGRASP_MAX_CONE_EDGES ${_edges} CACHE STRING "Most friction-cone edges per contact (3..32)")
set(SLICEGRASP_MAX_BEST ${_best} CACHE STRING "Longest best-K list of a plan (PlanResult::best)")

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

# On the host, firmware/ holds the on-board images' tests (they need the
# Cortex-M toolchain and QEMU, from scripts/install-deps.sh).
set(_onboard OFF)
if(NOT SLICEGRASP_BARE_METAL AND NOT CMAKE_CROSSCOMPILING AND SLICEGRASP_BUILD_TESTS
   AND NOT SLICEGRASP_ONBOARD STREQUAL "OFF")
  find_program(SLICEGRASP_ARM_GXX arm-none-eabi-g++)
  find_program(SLICEGRASP_ARM_NM arm-none-eabi-nm)
  find_program(SLICEGRASP_QEMU_SYSTEM_ARM qemu-system-arm)
  if(SLICEGRASP_ARM_GXX AND SLICEGRASP_ARM_NM AND SLICEGRASP_QEMU_SYSTEM_ARM)
    set(_onboard ON)
  elseif(SLICEGRASP_ONBOARD STREQUAL "ON")
    message(FATAL_ERROR "SLICEGRASP_ONBOARD=ON needs arm-none-eabi-g++, arm-none-eabi-nm and "
                        "qemu-system-arm on PATH (scripts/install-deps.sh installs them)")
  else()
    message(STATUS "slicegrasp: no arm-none-eabi-g++ or qemu-system-arm: on-board image tests skipped")
  endif()
endif()
if(SLICEGRASP_BARE_METAL OR _onboard)
  add_subdirectory(firmware)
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
