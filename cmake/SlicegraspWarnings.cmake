# slicegrasp_strict(target): the warning set every slicegrasp target builds with.
function(slicegrasp_strict target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wnull-dereference)
  if(SLICEGRASP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# slicegrasp_embedded(target): no exceptions, no RTTI (core, firmware_proto, HAL).
function(slicegrasp_embedded target)
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
endfunction()
