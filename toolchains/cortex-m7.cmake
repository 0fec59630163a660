# cortex-m7.cmake — Arm Cortex-M7 with the double-precision FPU (fpv5-d16),
# hard-float ABI. Matches QEMU's mps2-an500 board and STM32H7/F7, i.MX RT.
#   cmake --preset cortex-m7      (or -DCMAKE_TOOLCHAIN_FILE=toolchains/cortex-m7.cmake)
# The core keeps Real = double: the FPU does double in hardware.
set(SLICEGRASP_ARM_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(SLICEGRASP_ARM_BOARD mps2-an500 CACHE STRING "QEMU board the on-board image targets")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
