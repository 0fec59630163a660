# firmware/mps2 — board support of slicegrasp's on-board images on QEMU's MPS2
# boards (mps2-an500: Cortex-M7, mps2-an386: Cortex-M4F): startup, vectors,
# linker script, semihosting console, SysTick ticks, stack painting.
set(SLICEGRASP_ONBOARD_RAM_KIB 256 CACHE STRING
    "RAM budget of an on-board image, KiB: the linker script's RAM region (link fails above it)")
set(SLICEGRASP_ONBOARD_STACK_BYTES 12288 CACHE STRING
    "Stack the linker script reserves for an on-board image, bytes (part of the RAM budget)")
set(SLICEGRASP_RAM_KIB ${SLICEGRASP_ONBOARD_RAM_KIB})
set(SLICEGRASP_STACK_BYTES ${SLICEGRASP_ONBOARD_STACK_BYTES})
configure_file(mps2.ld.in ${CMAKE_CURRENT_BINARY_DIR}/mps2.ld @ONLY)

# An OBJECT library, so the vector table and the reset handler are always linked.
add_library(slicegrasp_mps2 OBJECT startup.cpp)
target_include_directories(slicegrasp_mps2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
slicegrasp_strict(slicegrasp_mps2)
slicegrasp_embedded(slicegrasp_mps2)
target_link_options(slicegrasp_mps2 INTERFACE
  -nostartfiles -T${CMAKE_CURRENT_BINARY_DIR}/mps2.ld)
set_property(TARGET slicegrasp_mps2 APPEND PROPERTY INTERFACE_LINK_DEPENDS
             ${CMAKE_CURRENT_BINARY_DIR}/mps2.ld)
