# cortex-m4f.cmake — Arm Cortex-M4 with the single-precision FPU (fpv4-sp-d16),
# hard-float ABI. Matches QEMU's mps2-an386 board and STM32F4/G4, nRF52.
#   cmake --preset cortex-m4f     (or -DCMAKE_TOOLCHAIN_FILE=toolchains/cortex-m4f.cmake)
# A double on this FPU is a software library call, so the core is built with
# Real = float (SLICEGRASP_REAL_FLOAT) and -Wdouble-promotion catches any
# expression that would silently fall back to double.
set(SLICEGRASP_ARM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(SLICEGRASP_ARM_BOARD mps2-an386 CACHE STRING "QEMU board the on-board image targets")
set(SLICEGRASP_REAL_FLOAT ON CACHE BOOL "Real = float on a single-precision FPU" FORCE)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
