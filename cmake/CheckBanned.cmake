# Fails when a source under DIR uses heap or exception identifiers outside comments.
# Usage: cmake -DDIR=<dir> -DSTAMP=<file> -P CheckBanned.cmake
file(GLOB_RECURSE sources "${DIR}/*.hpp" "${DIR}/*.cpp" "${DIR}/*.h" "${DIR}/*.c")
set(banned "new" "delete" "malloc" "calloc" "realloc" "free" "std::vector" "std::function"
           "std::string" "std::map" "std::unordered_map" "std::list" "std::deque"
           "std::shared_ptr" "std::unique_ptr" "make_shared" "make_unique" "throw" "try" "catch")
set(found "")
foreach(src IN LISTS sources)
  file(STRINGS "${src}" lines ENCODING UTF-8)
  set(lineno 0)
  foreach(line IN LISTS lines)
    math(EXPR lineno "${lineno} + 1")
    # drop // comments, then whole-line /* */ and * continuation lines
    string(REGEX REPLACE "//.*$" "" code "${line}")
    string(REGEX REPLACE "^[ \t]*(/\\*|\\*).*$" "" code "${code}")
    string(REGEX REPLACE "\"([^\"\\\\]|\\\\.)*\"" "\"\"" code "${code}")
    foreach(word IN LISTS banned)
      if(code MATCHES "(^|[^A-Za-z0-9_:])${word}([^A-Za-z0-9_]|$)")
        # `= delete` on special members is not a heap call.
        if(word STREQUAL "delete" AND code MATCHES "=[ \t]*delete")
          continue()
        endif()
        string(APPEND found "${src}:${lineno}: banned identifier '${word}': ${line}\n")
      endif()
    endforeach()
  endforeach()
endforeach()
if(found)
  message(FATAL_ERROR "${DIR} must not allocate or throw:\n${found}")
endif()
if(STAMP)
  file(WRITE "${STAMP}" "ok\n")
endif()
