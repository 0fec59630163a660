# firmware/onboard_plan — plan() on the target, on a compiled-in sample object.
#
# Bare metal: the image onboard_plan.elf (QEMU mps2-an500 for the Cortex-M7,
# mps2-an386 for the Cortex-M4F). Host: onboard_plan_reference (the same plan
# on the host build of the core) and, through ExternalProject, the Cortex-M
# builds of this project, with CTest entries that run their images under
# qemu-system-arm, compare them with the host and check their symbols.
set(SLICEGRASP_ONBOARD_OBJECT ${PROJECT_SOURCE_DIR}/data/bottle.obj CACHE FILEPATH
    "Mesh (OBJ, or ASCII PLY) the on-board sample is decimated from")
set(SLICEGRASP_ONBOARD_POINTS 2000 CACHE STRING
    "Most points of the on-board sample (and the image's point capacity)")

# The sample: a build step decimates the mesh into a C++ array.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_sample ${CMAKE_CURRENT_BINARY_DIR}/sample_points.cpp)
add_custom_command(OUTPUT ${_sample}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/make_sample.py
          ${SLICEGRASP_ONBOARD_OBJECT} ${SLICEGRASP_ONBOARD_POINTS} ${_sample}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/make_sample.py ${SLICEGRASP_ONBOARD_OBJECT}
  COMMENT "Decimating ${SLICEGRASP_ONBOARD_OBJECT} to at most ${SLICEGRASP_ONBOARD_POINTS} points"
  VERBATIM)
# The file's decimal literals are double; with Real = float they round once, on purpose.
set_source_files_properties(${_sample} PROPERTIES COMPILE_OPTIONS -Wno-float-conversion)

# The fixed-buffer formatter of the images' reports (also used by firmware/node_mps2).
add_library(slicegrasp_onboard_text STATIC text.cpp)
target_include_directories(slicegrasp_onboard_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(slicegrasp_onboard_text PUBLIC slicegrasp::core)
slicegrasp_strict(slicegrasp_onboard_text)
slicegrasp_embedded(slicegrasp_onboard_text)

add_library(slicegrasp_onboard_plan STATIC onboard_plan.cpp ${_sample})
target_include_directories(slicegrasp_onboard_plan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(slicegrasp_onboard_plan PUBLIC ONBOARD_MAX_POINTS=${SLICEGRASP_ONBOARD_POINTS})
target_link_libraries(slicegrasp_onboard_plan PUBLIC slicegrasp::core slicegrasp_onboard_text)
slicegrasp_strict(slicegrasp_onboard_plan)
slicegrasp_embedded(slicegrasp_onboard_plan)

if(SLICEGRASP_BARE_METAL)
  add_executable(onboard_plan main_mps2.cpp)
  target_link_libraries(onboard_plan PRIVATE slicegrasp_onboard_plan slicegrasp_mps2)
  slicegrasp_strict(onboard_plan)
  slicegrasp_embedded(onboard_plan)
  set_target_properties(onboard_plan PROPERTIES SUFFIX .elf)
  target_link_options(onboard_plan PRIVATE -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/onboard_plan.map
                                           -Wl,--print-memory-usage)
  return()
endif()

# ---- host ----
add_executable(onboard_plan_reference host_reference.cpp)
target_link_libraries(onboard_plan_reference PRIVATE slicegrasp_onboard_plan)
slicegrasp_strict(onboard_plan_reference)

include(ExternalProject)
# slicegrasp_onboard_image(NAME TOOLCHAIN MACHINE CPU): builds this project for
# a Cortex-M toolchain into build/onboard/NAME; sets ${NAME}_IMAGE.
function(slicegrasp_onboard_image name toolchain)
  set(dir ${PROJECT_BINARY_DIR}/onboard/${name})
  set(image ${dir}/firmware/onboard_plan/onboard_plan.elf)
  set(node_image ${dir}/firmware/node_mps2/node_image.elf)
  ExternalProject_Add(onboard_${name}
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${dir}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/toolchains/${toolchain}.cmake
               -DCMAKE_BUILD_TYPE=Release
               -DSLICEGRASP_ONBOARD_OBJECT=${SLICEGRASP_ONBOARD_OBJECT}
               -DSLICEGRASP_ONBOARD_POINTS=${SLICEGRASP_ONBOARD_POINTS}
               -DSLICEGRASP_WERROR=${SLICEGRASP_WERROR}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    BUILD_BYPRODUCTS ${image} ${node_image})
  set(${name}_IMAGE ${image} PARENT_SCOPE)
  set(${name}_NODE_IMAGE ${node_image} PARENT_SCOPE)
endfunction()

slicegrasp_onboard_image(cortex-m7 cortex-m7)
slicegrasp_onboard_image(cortex-m4f cortex-m4f)

set(_run ${CMAKE_CURRENT_SOURCE_DIR}/RunOnboard.cmake)
set(_check ${CMAKE_CURRENT_SOURCE_DIR}/CheckImageSymbols.cmake)
# The Cortex-M7 (double FPU) must plan what the host plans: exactly, unless
# this host build has Real = float (then to float's accuracy, as below).
set(_m7_tolerance "")
if(SLICEGRASP_REAL_FLOAT)
  set(_m7_tolerance -DTOLERANCE=1e-4)
endif()
add_test(NAME onboard.cortex_m7.plan_matches_host
  COMMAND ${CMAKE_COMMAND} -DQEMU=${SLICEGRASP_QEMU_SYSTEM_ARM} -DMACHINE=mps2-an500 -DCPU=cortex-m7
          -DIMAGE=${cortex-m7_IMAGE} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cortex-m7.report.txt
          -DREFERENCE=$<TARGET_FILE:onboard_plan_reference> ${_m7_tolerance} -P ${_run})
add_test(NAME onboard.cortex_m7.no_heap_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${SLICEGRASP_ARM_NM} -DIMAGE=${cortex-m7_IMAGE} -P ${_check})
# The Cortex-M4F (single FPU, Real = float) must plan what the host plans in
# double, its reals to float's accuracy (1e-4: Q, epsilon, d, advance in m,
# angles in rad), and never touch double.
add_test(NAME onboard.cortex_m4f.plan_matches_host
  COMMAND ${CMAKE_COMMAND} -DQEMU=${SLICEGRASP_QEMU_SYSTEM_ARM} -DMACHINE=mps2-an386 -DCPU=cortex-m4
          -DIMAGE=${cortex-m4f_IMAGE} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cortex-m4f.report.txt
          -DREFERENCE=$<TARGET_FILE:onboard_plan_reference> -DTOLERANCE=1e-4 -P ${_run})
add_test(NAME onboard.cortex_m4f.no_heap_no_double_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${SLICEGRASP_ARM_NM} -DIMAGE=${cortex-m4f_IMAGE} -DNO_DOUBLE=ON -P ${_check})
set_tests_properties(onboard.cortex_m7.plan_matches_host onboard.cortex_m4f.plan_matches_host
                     PROPERTIES TIMEOUT 900)
# The gripper node's logic (drivers/node) on each Cortex-M, stub peripherals
# behind the HAL (firmware/node_mps2): it must run its scripted second and pass
# its own checks, and link no allocator or exception runtime.
# (On the M4F without NO_DOUBLE: firmware_proto's pack/unpack scale with double
# constants, C99 literals, so the M4F node links software double; docs/onboard.md.)
foreach(_t cortex-m7:mps2-an500:cortex-m7 cortex-m4f:mps2-an386:cortex-m4)
  string(REPLACE ":" ";" _t ${_t})
  list(GET _t 0 _name)
  list(GET _t 1 _machine)
  list(GET _t 2 _cpu)
  add_test(NAME node_image.${_name}.runs
    COMMAND ${CMAKE_COMMAND} -DQEMU=${SLICEGRASP_QEMU_SYSTEM_ARM} -DMACHINE=${_machine} -DCPU=${_cpu}
            -DIMAGE=${${_name}_NODE_IMAGE} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${_name}.node.txt
            -DTIMEOUT=120 -P ${_run})
  add_test(NAME node_image.${_name}.no_heap_symbols
    COMMAND ${CMAKE_COMMAND} -DNM=${SLICEGRASP_ARM_NM} -DIMAGE=${${_name}_NODE_IMAGE} -P ${_check})
endforeach()
