// firmware/mps2/board.hpp — the little an on-board image needs from an Arm MPS2 board under QEMU.
//
// Why it exists: the on-board images prove the core on a real instruction set
// (Cortex-M7 on mps2-an500, Cortex-M4F on mps2-an386). This is their whole
// board support: console text and exit through semihosting, a tick counter
// (SysTick), and the stack's high-water mark. Nothing here allocates; nothing
// here uses newlib's stdio (whose printf pulls in malloc).
//
// Semihosting needs a debugger or QEMU's `-semihosting-config enable=on`: on a
// board without one, `bkpt 0xAB` halts the core. A firmware integrator
// replaces this file's functions (console on a UART, a hardware cycle counter
// such as the M7's DWT->CYCCNT) and keeps the rest.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mps2 {

/// The image's entry point, which the image defines: called after reset with
/// the FPU on, .data copied, .bss zeroed and static constructors run. Its
/// return value becomes QEMU's exit status. (C++ forbids calling main().)
int image_main();

/// Writes a NUL-terminated string to the host's console (SYS_WRITE0).
void console_write(const char* text) noexcept;

/// Ends the program with `code` as QEMU's exit status (SYS_EXIT_EXTENDED).
[[noreturn]] void exit(int code) noexcept;

/// Starts SysTick on the processor clock, free-running, counting its wraps in
/// an interrupt so ticks() is 64-bit. Under QEMU the processor clock is a
/// virtual clock: with `-icount shift=0` one instruction takes one nanosecond
/// of it, so ticks convert to instructions (see calibrate_ticks()).
void ticks_start() noexcept;
/// Ticks since ticks_start(), monotonic.
std::uint64_t ticks() noexcept;
/// Tick rate of ticks(): the board's processor clock, Hz, as QEMU models it.
std::uint32_t tick_hz() noexcept;

/// Runs `iterations` of a two-instruction loop (subs, bne) and returns the
/// ticks it took: with -icount the caller gets instructions per tick from it
/// without trusting any documented clock rate.
std::uint64_t calibrate_ticks(std::uint32_t iterations) noexcept;

/// Bytes of stack ever used since reset: the reset handler paints the stack
/// with a pattern, this finds the deepest word overwritten.
std::size_t stack_high_water() noexcept;
/// Bytes reserved for the stack by the linker script.
std::size_t stack_size() noexcept;

}  // namespace mps2
