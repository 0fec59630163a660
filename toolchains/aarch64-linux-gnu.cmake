# aarch64-linux-gnu.cmake — 64-bit Arm Linux (robot computers: Jetson, Raspberry
# Pi 4/5, i.MX 8), with Debian's g++-aarch64-linux-gnu and its cross libc.
#   cmake --preset aarch64        (or -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64-linux-gnu.cmake)
# Test executables run on an x86-64 host through qemu-aarch64 (Debian's
# qemu-user), which CTest uses as the cross-compiling emulator.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(_triple aarch64-linux-gnu)
set(_sysroot /usr/${_triple})
find_program(CMAKE_C_COMPILER ${_triple}-gcc REQUIRED)
find_program(CMAKE_CXX_COMPILER ${_triple}-g++ REQUIRED)

# No fused multiply-add (GCC contracts a * b + c by default on aarch64): products
# are rounded as on x86-64, so the target plans the same grasps as the host.
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off")

find_program(SLICEGRASP_QEMU_AARCH64 qemu-aarch64)
if(SLICEGRASP_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${SLICEGRASP_QEMU_AARCH64} -L ${_sysroot})
endif()

# Target libraries from the cross sysroot only; header-only packages (Eigen,
# doctest) through their CMake configs on the host.
set(CMAKE_FIND_ROOT_PATH ${_sysroot})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
