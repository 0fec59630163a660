# Tests: doctest suites, one executable per public area, each one CTest entry.
find_package(doctest REQUIRED)

add_library(slicegrasp_test_main OBJECT test_main.cpp)
target_link_libraries(slicegrasp_test_main PUBLIC doctest::doctest slicegrasp::core)
target_include_directories(slicegrasp_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# With Real = float (SLICEGRASP_REAL_FLOAT) the tests still write their
# shapes and expected values as double literals and compute their independent
# answers in double on purpose; narrowing those to Real where they enter the
# core is what the tests mean, so these three warnings are off for the tests
# only (the core, tools and benchmarks keep them).
function(slicegrasp_test_float_literals target)
  if(SLICEGRASP_REAL_FLOAT)
    target_compile_options(${target} PRIVATE -Wno-float-conversion -Wno-double-promotion
                                             -Wno-conversion)
  endif()
endfunction()

# slicegrasp_test(NAME SOURCES...): builds test_NAME and registers it as CTest "NAME".
function(slicegrasp_test name)
  add_executable(test_${name} ${ARGN})
  target_link_libraries(test_${name} PRIVATE slicegrasp_test_main)
  slicegrasp_strict(test_${name})
  slicegrasp_test_float_literals(test_${name})
  add_test(NAME ${name} COMMAND test_${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600)
endfunction()

slicegrasp_test(core.octree test_octree.cpp)
slicegrasp_test(core.normals test_normals.cpp)
slicegrasp_test(core.pca test_pca.cpp)
slicegrasp_test(core.pool test_pool.cpp)
slicegrasp_test(core.slicing test_slicing.cpp)
slicegrasp_test(core.tendon test_tendon.cpp)
slicegrasp_test(core.complete test_complete.cpp)
slicegrasp_test(core.zero_heap test_zero_heap.cpp)
if(TARGET slicegrasp_refine)
  # refinement (host only: libccd); the zero-heap test covers it where it exists
  slicegrasp_test(core.refine test_refine.cpp)
  target_link_libraries(test_core.refine PRIVATE slicegrasp::refine)
  target_link_libraries(test_core.zero_heap PRIVATE slicegrasp::refine ccd)
  target_compile_definitions(test_core.zero_heap PRIVATE SLICEGRASP_HAS_REFINE=1)
endif()
# The counting allocator replaces malloc: keep the optimiser from eliding the probe.
target_compile_options(test_core.zero_heap PRIVATE -fno-builtin-malloc -fno-builtin-free)

# slicegrasp_headers_alone(TEST TARGET LINK HEADERS...): one translation unit per
# header (as included, e.g. slicegrasp/plan.hpp), compiled with -fno-exceptions
# -fno-rtti and the strict warnings by the object library TARGET (linking LINK for
# the include paths); CTest entry TEST builds it.
function(slicegrasp_headers_alone test target link)
  set(tus "")
  foreach(h IN LISTS ARGN)
    string(MAKE_C_IDENTIFIER ${h} stem)
    set(tu ${CMAKE_CURRENT_BINARY_DIR}/header_alone/${stem}.cpp)
    file(WRITE ${tu}.in "#include \"${h}\"\n")
    configure_file(${tu}.in ${tu} COPYONLY)
    list(APPEND tus ${tu})
  endforeach()
  add_library(${target} OBJECT ${tus})
  target_link_libraries(${target} PRIVATE ${link})
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
  slicegrasp_strict(${target})
  add_test(NAME ${test} COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target ${target})
endfunction()

# Each public header compiles on its own (one translation unit per header).
file(GLOB _core_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/core/include
     ${PROJECT_SOURCE_DIR}/core/include/slicegrasp/*.hpp)
slicegrasp_headers_alone(core.headers_compile_alone slicegrasp_header_alone slicegrasp::core ${_core_headers})

# The banned-identifier check also runs as a test, so a CTest run reports it.
add_test(NAME core.no_heap_identifiers
         COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/core -P ${PROJECT_SOURCE_DIR}/cmake/CheckBanned.cmake)

# The 6-D hull against qhull (reference only; the core never links qhull).
# A cross build (aarch64) has no target qhull: those suites are skipped there.
if(CMAKE_CROSSCOMPILING)
  find_library(QHULL_R_LIB qhull_r)
else()
  find_library(QHULL_R_LIB qhull_r REQUIRED)
endif()
if(QHULL_R_LIB)
  slicegrasp_test(core.hull test_hull.cpp)
  target_link_libraries(test_core.hull PRIVATE ${QHULL_R_LIB})
  slicegrasp_test(core.quality test_quality.cpp)
  target_link_libraries(test_core.quality PRIVATE ${QHULL_R_LIB})
  slicegrasp_test(core.plan test_plan.cpp)
  target_link_libraries(test_core.plan PRIVATE ${QHULL_R_LIB})
else()
  message(STATUS "slicegrasp: no qhull_r for this target; core.hull, core.quality, core.plan skipped")
endif()

# host_tools: the loader and the command line (only when the tools are built).
if(TARGET slicegrasp_hostio)
  find_package(nlohmann_json 3 REQUIRED)
  slicegrasp_test(host.mesh_io test_mesh_io.cpp)
  target_link_libraries(test_host.mesh_io PRIVATE slicegrasp::hostio)
  target_compile_definitions(test_host.mesh_io PRIVATE SLICEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  slicegrasp_test(host.cli test_cli.cpp)
  target_link_libraries(test_host.cli PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_host.cli PRIVATE SLICEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                   SLICEGRASP_CLI="$<TARGET_FILE:slicegrasp>")
  add_dependencies(test_host.cli slicegrasp)
  if(TARGET slicegrasp_planjson)  # the driver's reader of the same file
    target_link_libraries(test_host.cli PRIVATE slicegrasp_planjson)
    target_compile_definitions(test_host.cli PRIVATE SLICEGRASP_HAVE_PLANJSON=1)
  endif()
  if(TARGET slicegrasp-mock AND TARGET slicegrasp-gripper)  # their option checks (no bus needed)
    target_compile_definitions(test_host.cli PRIVATE SLICEGRASP_MOCK="$<TARGET_FILE:slicegrasp-mock>"
                                                     SLICEGRASP_GRIPPER="$<TARGET_FILE:slicegrasp-gripper>")
    add_dependencies(test_host.cli slicegrasp-mock slicegrasp-gripper)
  endif()

  # slicegrasp_cli_suites(EXE SOURCE PREFIX SUITES...): a doctest executable that
  # runs the command line; one CTest entry PREFIX.SUITE per doctest suite of it.
  function(slicegrasp_cli_suites exe source prefix)
    add_executable(${exe} ${source})
    target_link_libraries(${exe} PRIVATE slicegrasp_test_main slicegrasp::hostio)
    target_compile_definitions(${exe} PRIVATE SLICEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              SLICEGRASP_CLI="$<TARGET_FILE:slicegrasp>")
    slicegrasp_strict(${exe})
    add_dependencies(${exe} slicegrasp)
    foreach(suite IN LISTS ARGN)
      add_test(NAME ${prefix}.${suite} COMMAND ${exe} --test-suite=${prefix}.${suite})
      set_tests_properties(${prefix}.${suite} PROPERTIES TIMEOUT 600)
    endforeach()
  endfunction()
  # Issue #7's inputs (test_inputs.cpp), gripper file, report and batch (test_batch.cpp).
  slicegrasp_cli_suites(test_host.inputs test_inputs.cpp host.inputs
                        readers prepare testmodels bad_table ten_million mutated)
  slicegrasp_cli_suites(test_host.batch test_batch.cpp host gripper_file report batch)
  # Pictures: the SVG parsed (test_render.cpp); the HTML page in headless Chromium
  # (html_screenshot.py; fails when chromium is missing: scripts/install-deps.sh).
  slicegrasp_cli_suites(test_host.render test_render.cpp host.render svg)
  slicegrasp_cli_suites(test_host.scan test_scan.cpp host scan scan.complete)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME host.render.html_screenshot
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/html_screenshot.py
                   $<TARGET_FILE:slicegrasp> ${PROJECT_SOURCE_DIR}/data/apple.ply
                   ${CMAKE_CURRENT_BINARY_DIR}/html_screenshot)
  set_tests_properties(host.render.html_screenshot PROPERTIES TIMEOUT 300)
endif()

# The core's hull against qhull on every evaluated candidate of the bundled samples.
if(TARGET slicegrasp_hostio)
  slicegrasp_test(core.samples_quality test_samples_quality.cpp)
  target_link_libraries(test_core.samples_quality PRIVATE slicegrasp::hostio ${QHULL_R_LIB})
  target_include_directories(test_core.samples_quality PRIVATE ${PROJECT_SOURCE_DIR}/host_tools)
  target_compile_definitions(test_core.samples_quality PRIVATE SLICEGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The gripper on the bus: protocol, node logic and drivers (tests/can/).
add_subdirectory(can)
