# Fails when a linked bare-metal image holds a heap or exception-unwinding symbol.
#   cmake -DNM=arm-none-eabi-nm -DIMAGE=x.elf [-DNO_DOUBLE=ON] -P CheckImageSymbols.cmake
# Banned: malloc/free/calloc/realloc (and newlib's _r and nano variants, sbrk),
# operator new/delete, the C++ exception runtime (__cxa_*, personality
# routines, _Unwind_*, __aeabi_unwind_cpp_pr*). NO_DOUBLE=ON also bans the
# soft-float double helpers (__aeabi_d*): a single-precision build must not
# fall back to double.
execute_process(COMMAND ${NM} --demangle ${IMAGE} OUTPUT_VARIABLE syms RESULT_VARIABLE rc)
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "${NM} ${IMAGE} failed")
endif()
set(patterns
  "^_?_?(malloc|free|calloc|realloc|memalign|aligned_alloc|posix_memalign)$"
  "^_?(malloc|free|calloc|realloc|memalign)_r$" "^_?nano_(malloc|free|realloc|calloc)"
  "^_?_?sbrk(_r)?$" "^operator new" "^operator delete"
  "^__cxa_" "^__gxx_personality" "^_Unwind_" "^__aeabi_unwind_cpp_pr" "^__gnu_unwind")
if(NO_DOUBLE)
  list(APPEND patterns "^__aeabi_d" "^__aeabi_(f2d|d2f|i2d|ui2d|l2d|ul2d)$")
endif()
string(REPLACE "\n" ";" lines "${syms}")
set(found "")
set(count 0)
foreach(l IN LISTS lines)
  if(l MATCHES "^[0-9a-fA-F ]+ [A-Za-z] (.+)$")
    set(name "${CMAKE_MATCH_1}")
    math(EXPR count "${count} + 1")
    foreach(p IN LISTS patterns)
      if(name MATCHES "${p}")
        string(APPEND found "  ${name}\n")
        break()
      endif()
    endforeach()
  endif()
endforeach()
if(count EQUAL 0)
  message(FATAL_ERROR "${IMAGE}: no symbols read (stripped image?)")
endif()
if(found)
  message(FATAL_ERROR "${IMAGE} links banned symbols:\n${found}")
endif()
message("${IMAGE}: ${count} symbols, no heap, no exception runtime")
