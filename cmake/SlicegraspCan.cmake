# Helpers for the CAN parts (firmware_proto/, hal/, drivers/).

# slicegrasp_strict_c(target): the C counterpart of slicegrasp_strict (C99 sources).
function(slicegrasp_strict_c target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion
    -Wcast-align -Wnull-dereference -Wstrict-prototypes -Wmissing-prototypes)
  if(SLICEGRASP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# slicegrasp_no_heap_check(target name dir): the build of `target` fails when a
# source under `dir` names a heap or exception identifier (cmake/CheckBanned.cmake);
# `name` names the check (a target <name>_banned_check and a CTest entry).
function(slicegrasp_no_heap_check target name dir)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/${name}_banned_identifiers.ok)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${dir}/*.h ${dir}/*.c ${dir}/*.hpp ${dir}/*.cpp)
  add_custom_command(OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -DDIR=${dir} -DSTAMP=${stamp}
            -P ${PROJECT_SOURCE_DIR}/cmake/CheckBanned.cmake
    DEPENDS ${sources} ${PROJECT_SOURCE_DIR}/cmake/CheckBanned.cmake
    COMMENT "Checking ${dir} for heap and exception identifiers")
  add_custom_target(${name}_banned_check DEPENDS ${stamp})
  add_dependencies(${target} ${name}_banned_check)
  if(SLICEGRASP_BUILD_TESTS)
    add_test(NAME can.no_heap_identifiers.${name}
             COMMAND ${CMAKE_COMMAND} -DDIR=${dir} -P ${PROJECT_SOURCE_DIR}/cmake/CheckBanned.cmake)
  endif()
endfunction()
