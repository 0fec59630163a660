// firmware/mps2/startup.cpp — reset, vectors, FPU, semihosting and SysTick for MPS2 images.
//
// Memory layout (mps2.ld): the stack sits at the bottom of RAM, so an overflow
// runs off the start of RAM into unmapped space and faults instead of
// silently overwriting .data/.bss; the initial stack pointer is the first word
// of the image, the vectors follow.
#include <cstdint>
#include <cstring>

#include "board.hpp"

extern "C" {
// From the linker script.
extern std::uint32_t __stack_bottom, __stack_top;
extern std::uint32_t __data_start, __data_end, __data_load;
extern std::uint32_t __bss_start, __bss_end;
extern void (*__preinit_array_start[])(), (*__preinit_array_end[])();
extern void (*__init_array_start[])(), (*__init_array_end[])();

void Reset_Handler();
[[noreturn]] void slicegrasp_reset_continue() noexcept;
void Fault_Handler();
void SysTick_Handler();
}

namespace {

constexpr std::uint32_t kPaint = 0xA5A5A5A5u;

// Semihosting operations (Arm's "Semihosting for AArch32 and AArch64").
constexpr int kSysWrite0 = 0x04;
constexpr int kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

int semihost(int op, const void* arg) noexcept {
  register int r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

// System control registers (Armv7-M ARM, B3.2).
volatile std::uint32_t& reg(std::uintptr_t addr) noexcept {
  return *reinterpret_cast<volatile std::uint32_t*>(addr);
}
constexpr std::uintptr_t kSysTickCsr = 0xE000E010, kSysTickRvr = 0xE000E014,
                         kSysTickCvr = 0xE000E018, kIcsr = 0xE000ED04;
constexpr std::uint32_t kReload = 0x00FFFFFFu;  // 24-bit SysTick, full range
constexpr std::uint32_t kIcsrPendStSet = 1u << 26;
// QEMU's MPS2 FPGA images run the processor (and SysTick's processor-clock
// source) at 25 MHz.
constexpr std::uint32_t kCpuHz = 25000000u;

volatile std::uint32_t g_wraps = 0;

}  // namespace

// Reset, after the FPU is on: C++ may run from here.
extern "C" [[noreturn]] void slicegrasp_reset_continue() noexcept {
  // Paint the stack below the current frame, so stack_high_water() can find
  // how deep it ever went.
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &__stack_bottom; p < sp - 16; ++p) *p = kPaint;
  std::memcpy(&__data_start, &__data_load,
              static_cast<std::size_t>(&__data_end - &__data_start) * sizeof(std::uint32_t));
  std::memset(&__bss_start, 0,
              static_cast<std::size_t>(&__bss_end - &__bss_start) * sizeof(std::uint32_t));
  for (auto f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto f = __init_array_start; f < __init_array_end; ++f) (*f)();
  mps2::exit(mps2::image_main());
}

// The FPU must be on before any floating-point instruction, and the compiler
// may use FPU registers anywhere in C++: so this part is assembly.
extern "C" __attribute__((naked, noreturn)) void Reset_Handler() {
  asm volatile(
      "ldr r0, =0xE000ED88\n"  // CPACR
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"  // CP10, CP11: full access
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b slicegrasp_reset_continue\n");
}

extern "C" void Fault_Handler() {
  mps2::console_write("mps2: fault (hard fault, bus fault or stack overflow)\n");
  mps2::exit(3);
}

extern "C" void SysTick_Handler() { g_wraps = g_wraps + 1; }

// Core exception vectors 1..15 (the initial stack pointer, vector 0, is the
// image's first word, placed by the linker script). No device interrupt is used.
using Handler = void (*)();
extern "C" __attribute__((section(".vectors"), used)) const Handler g_vectors[15] = {
    Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    nullptr,       nullptr,       nullptr,       nullptr,       Fault_Handler, Fault_Handler,
    nullptr,       Fault_Handler, SysTick_Handler};

// newlib's assert() (a Debug build of Eigen) would format with fiprintf,
// which allocates: this one prints the bare facts and stops.
extern "C" [[noreturn]] void __assert_func(const char* file, int, const char*, const char* expr) {
  mps2::console_write("assertion failed: ");
  mps2::console_write(expr);
  mps2::console_write(" in ");
  mps2::console_write(file);
  mps2::console_write("\n");
  mps2::exit(4);
}
extern "C" [[noreturn]] void abort() { mps2::exit(5); }

namespace mps2 {

void console_write(const char* text) noexcept { semihost(kSysWrite0, text); }

void exit(int code) noexcept {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  semihost(kSysExitExtended, block);
  for (;;) asm volatile("wfi");
}

void ticks_start() noexcept {
  reg(kSysTickCsr) = 0;
  reg(kSysTickRvr) = kReload;
  reg(kSysTickCvr) = 0;
  g_wraps = 0;
  reg(kSysTickCsr) = 0x7;  // processor clock, interrupt on wrap, enable
}

// The counter runs 0 (just written, or just wrapped), R, R-1, ..., 1, 0, ...
// and pends its interrupt on each step from 1 to 0, which is where a period
// of R + 1 ticks ends: within a period the count is 0 at value 0, else R + 1 - value.
std::uint64_t ticks() noexcept {
  asm volatile("cpsid i" ::: "memory");
  std::uint32_t wraps = g_wraps;
  const std::uint32_t now = reg(kSysTickCvr);
  if ((reg(kIcsr) & kIcsrPendStSet) != 0) ++wraps;  // wrapped, interrupt not yet taken
  asm volatile("cpsie i" ::: "memory");
  const std::uint32_t in_period = now == 0 ? 0u : kReload + 1u - now;
  return static_cast<std::uint64_t>(wraps) * (kReload + 1u) + in_period;
}

std::uint32_t tick_hz() noexcept { return kCpuHz; }

std::uint64_t calibrate_ticks(std::uint32_t iterations) noexcept {
  const std::uint64_t t0 = ticks();
  asm volatile(
      "1: subs %0, %0, #1\n"
      "bne 1b\n"
      : "+r"(iterations)::"cc");
  return ticks() - t0;
}

std::size_t stack_high_water() noexcept {
  const std::uint32_t* p = &__stack_bottom;
  while (p < &__stack_top && *p == kPaint) ++p;
  return static_cast<std::size_t>(&__stack_top - p) * sizeof(std::uint32_t);
}

std::size_t stack_size() noexcept {
  return static_cast<std::size_t>(&__stack_top - &__stack_bottom) * sizeof(std::uint32_t);
}

}  // namespace mps2
