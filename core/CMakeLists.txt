# slicegrasp::core — the allocation-free planner. No heap, no exceptions, no RTTI.
add_library(slicegrasp_core STATIC
  src/types.cpp
  src/gripper.cpp
  src/octree.cpp
  src/normals.cpp
  src/pca.cpp
  src/pool.cpp
  src/slicing.cpp
  src/wrench.cpp
  src/hull6.cpp
  src/quality.cpp
  src/plan.cpp
  src/tendon.cpp
  src/complete.cpp)
add_library(slicegrasp::core ALIAS slicegrasp_core)
target_include_directories(slicegrasp_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(slicegrasp_core PUBLIC Eigen3::Eigen)
# Fixed-size Eigen types only; EIGEN_RUNTIME_NO_MALLOC lets the zero-heap test
# make any Eigen heap use an assertion failure. Public so every TU agrees.
target_compile_definitions(slicegrasp_core PUBLIC EIGEN_RUNTIME_NO_MALLOC
                                                  EIGEN_DONT_PARALLELIZE)
target_compile_definitions(slicegrasp_core PUBLIC
  SLICEGRASP_MAX_CONE_EDGES=${SLICEGRASP_MAX_CONE_EDGES} SLICEGRASP_MAX_BEST=${SLICEGRASP_MAX_BEST})
if(SLICEGRASP_REAL_FLOAT)
  # Real = float everywhere (types.hpp); public so every TU sees the same types.
  target_compile_definitions(slicegrasp_core PUBLIC SLICEGRASP_REAL_FLOAT=1)
endif()
slicegrasp_strict(slicegrasp_core)
slicegrasp_embedded(slicegrasp_core)
set_target_properties(slicegrasp_core PROPERTIES OUTPUT_NAME slicegrasp_core)
if(NOT SLICEGRASP_BARE_METAL)
  # Linkable into shared objects (ROS nodes). Not on bare metal, where PIC
  # would route every global through a GOT for nothing.
  set_target_properties(slicegrasp_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

# The build fails when core/ uses a heap or exception identifier.
set(_stamp ${CMAKE_CURRENT_BINARY_DIR}/banned_identifiers.ok)
file(GLOB_RECURSE _core_sources CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/include/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_custom_command(OUTPUT ${_stamp}
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR} -DSTAMP=${_stamp}
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckBanned.cmake
  DEPENDS ${_core_sources} ${PROJECT_SOURCE_DIR}/cmake/CheckBanned.cmake
  COMMENT "Checking core/ for heap and exception identifiers")
add_custom_target(slicegrasp_core_banned_check DEPENDS ${_stamp})
add_dependencies(slicegrasp_core slicegrasp_core_banned_check)

# slicegrasp::refine — section III-D, the mesh refinement with libccd (Debian
# libccd-dev; only its allocation-free MPR tests are used). Same rules as the
# core (no heap, no exceptions, no RTTI). Built for the host; a cross build has
# no target libccd in Debian's archive and skips it (the on-board images plan
# with the slice model only; refinement runs where the mesh is).
if(NOT CMAKE_CROSSCOMPILING)
  find_package(ccd CONFIG REQUIRED)   # Debian: <libdir>/ccd/ccd-config.cmake
  add_library(slicegrasp_refine STATIC src/refine.cpp)
  add_library(slicegrasp::refine ALIAS slicegrasp_refine)
  target_link_libraries(slicegrasp_refine PUBLIC slicegrasp_core PRIVATE ccd)
  slicegrasp_strict(slicegrasp_refine)
  slicegrasp_embedded(slicegrasp_refine)
  set_target_properties(slicegrasp_refine PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
