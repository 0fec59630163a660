# slicegrasp::proto — the CAN protocol (ids, pack/unpack, CRC-8 J1850, E2E receiver).
# Plain C99, no heap: the same sources build for the node firmware and the host.
add_library(slicegrasp_proto STATIC src/protocol.c)
add_library(slicegrasp::proto ALIAS slicegrasp_proto)
target_include_directories(slicegrasp_proto PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(slicegrasp_proto PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                  C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
slicegrasp_strict_c(slicegrasp_proto)
slicegrasp_no_heap_check(slicegrasp_proto firmware_proto ${CMAKE_CURRENT_SOURCE_DIR})
