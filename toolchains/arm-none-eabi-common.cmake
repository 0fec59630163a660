# arm-none-eabi-common.cmake — what every bare-metal Arm toolchain file shares.
#
# Included by cortex-m7.cmake and cortex-m4f.cmake after they set
# SLICEGRASP_ARM_CPU_FLAGS. Uses Debian's gcc-arm-none-eabi (compiler and
# binutils found by their triple on PATH) with newlib-nano.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_CROSSCOMPILING ON)

set(_triple arm-none-eabi)
find_program(CMAKE_C_COMPILER ${_triple}-gcc REQUIRED)
find_program(CMAKE_CXX_COMPILER ${_triple}-g++ REQUIRED)
find_program(CMAKE_ASM_COMPILER ${_triple}-gcc REQUIRED)
foreach(tool ar ranlib nm objcopy objdump size readelf strip)
  string(TOUPPER ${tool} _var)
  find_program(CMAKE_${_var} ${_triple}-${tool} REQUIRED)
endforeach()

# No host program can run and no shared library exists: test compiles link a
# static library instead of an executable (there is no startup code yet).
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# -ffp-contract=off: no fused multiply-add, so every product is rounded as on
# x86-64 and the target plans the same grasps as the host (see toolchains/README.md).
set(CMAKE_C_FLAGS_INIT "${SLICEGRASP_ARM_CPU_FLAGS} -ffp-contract=off -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${SLICEGRASP_ARM_CPU_FLAGS} -ffp-contract=off -ffunction-sections -fdata-sections -fno-threadsafe-statics")
set(CMAKE_ASM_FLAGS_INIT "${SLICEGRASP_ARM_CPU_FLAGS}")
# newlib-nano; --gc-sections drops every function nothing calls.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${SLICEGRASP_ARM_CPU_FLAGS} --specs=nano.specs -Wl,--gc-sections")

# Libraries and headers for the target come from the toolchain's sysroot only;
# header-only packages (Eigen) are found through their CMake config on the host.
set(CMAKE_FIND_ROOT_PATH /usr/lib/${_triple})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
