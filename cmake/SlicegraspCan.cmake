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

# slicegrasp_no_heap_check(target dir): the build of `target` fails when a source
# under `dir` names a heap or exception identifier (cmake/CheckBanned.cmake).
function(slicegrasp_no_heap_check target dir)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/${target}_banned_identifiers.ok)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${dir}/*.h ${dir}/*.c ${dir}/*.hpp ${dir}/*.cpp)
  add_custom_command(OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -DDIR=${dir} -DSTAMP=${stamp}
            -P ${PROJECT_SOURCE_DIR}/cmake/CheckBanned.cmake
    DEPENDS ${sources} ${PROJECT_SOURCE_DIR}/cmake/CheckBanned.cmake
    COMMENT "Checking ${dir} for heap and exception identifiers")
  add_custom_target(${target}_banned_check DEPENDS ${stamp})
  add_dependencies(${target} ${target}_banned_check)
endfunction()
