# slicegrasp_bench — timing tables for the core (octree build, slab queries,
# kNN, normals, contact search). It prints a markdown table and exits 0 unless
# a core call fails or a query disagrees with brute force; a --quick run is the
# bench.core.quick test (below). See docs/benchmarks.md.
#
# Built with the project's optimisation flags for the chosen build type (use
# -DCMAKE_BUILD_TYPE=Release); nothing here adds -march=native or other tuning,
# so the numbers describe the same core a user links.
add_executable(slicegrasp_bench bench_core.cpp)
target_link_libraries(slicegrasp_bench PRIVATE slicegrasp::core)
slicegrasp_strict(slicegrasp_bench)

# Printed in the machine section of the report.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _slicegrasp_bench_bt)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_slicegrasp_bench_bt}}" _slicegrasp_bench_flags)
target_compile_definitions(slicegrasp_bench PRIVATE
  "SLICEGRASP_BENCH_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\""
  "SLICEGRASP_BENCH_CXX_FLAGS=\"${_slicegrasp_bench_flags}\"")

# slicegrasp_bench_quality — epsilon against qhull by number of contacts, and the
# whole plan() per object beside the paper's Table 1. qhull is a baseline only.
find_library(SLICEGRASP_QHULL_R qhull_r REQUIRED)
add_executable(slicegrasp_bench_quality bench_quality.cpp)
target_include_directories(slicegrasp_bench_quality PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(slicegrasp_bench_quality PRIVATE slicegrasp::core ${SLICEGRASP_QHULL_R})
if(TARGET slicegrasp_hostio)  # the bundled samples need the mesh loader
  target_link_libraries(slicegrasp_bench_quality PRIVATE slicegrasp::hostio)
  target_compile_definitions(slicegrasp_bench_quality PRIVATE SLICEGRASP_HAVE_HOSTIO
                             "SLICEGRASP_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
endif()
slicegrasp_strict(slicegrasp_bench_quality)

# slicegrasp_bench_refine — the slicing search beside the mesh-collision closing
# it replaces (libccd), and the refinement of the best grasps (issue #5).
if(TARGET slicegrasp_refine)
  add_executable(slicegrasp_bench_refine bench_refine.cpp)
  target_include_directories(slicegrasp_bench_refine PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(slicegrasp_bench_refine PRIVATE slicegrasp::refine)
  if(TARGET slicegrasp_hostio)  # the bundled samples need the mesh loader
    target_link_libraries(slicegrasp_bench_refine PRIVATE slicegrasp::hostio)
    target_compile_definitions(slicegrasp_bench_refine PRIVATE SLICEGRASP_HAVE_HOSTIO
                               "SLICEGRASP_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
  endif()
  slicegrasp_strict(slicegrasp_bench_refine)
endif()

# Each benchmark exits non-zero when a core call fails, and the first two also
# when a check of their answers fails (the octree's slab and kNN queries against
# brute force; epsilon against qhull, one plan pass against two). A --quick run
# of each is a test, so a benchmark that no longer builds, runs or agrees is
# caught here; its times are not checked (missed targets are reported in its
# output only).
if(SLICEGRASP_BUILD_TESTS)
  add_test(NAME bench.core.quick COMMAND slicegrasp_bench --quick)
  add_test(NAME bench.quality.quick COMMAND slicegrasp_bench_quality --quick)
  set(_slicegrasp_bench_tests bench.core.quick bench.quality.quick)
  if(TARGET slicegrasp_bench_refine)
    add_test(NAME bench.refine.quick COMMAND slicegrasp_bench_refine --quick)
    list(APPEND _slicegrasp_bench_tests bench.refine.quick)
  endif()
  set_tests_properties(${_slicegrasp_bench_tests} PROPERTIES TIMEOUT 300)
endif()
