// Reset and exception entry for the MPS2-AN386 image: vector table, C/C++ runtime
// set-up (.data copy, .bss zero, constructors), FPU on, stack paint, SysTick, image_main.
// There is no crt0 (-nostartfiles) and no heap.
#include <cstddef>
#include <cstdint>

#include "arcpilot/hal/mps2/cmsdk_uart.hpp"
#include "arcpilot/hal/mps2/semihost.hpp"
#include "arcpilot/hal/mps2/stack_paint.hpp"
#include "arcpilot/hal/mps2/systick.hpp"
#include "arcpilot/hal/mps2/wake_timer.hpp"
#include "image_main.hpp"

extern "C" {
// Linker script symbols (toolchain/mps2-an386.ld).
extern std::uint32_t __stack_top[];
extern std::uint32_t __data_start[];
extern std::uint32_t __data_end[];
extern const std::uint32_t __data_load[];
extern std::uint32_t __bss_start[];
extern std::uint32_t __bss_end[];
using InitFn = void (*)();
extern const InitFn __init_array_start[];
extern const InitFn __init_array_end[];

[[noreturn]] void Reset_Handler();
void SysTick_Handler();
void Nmi_Handler();
void Uart0Rx_Handler();
void Uart0Tx_Handler();
void Timer0_Handler();
[[noreturn]] void HardFault_Handler();
[[noreturn]] void Default_Handler();

// Statically constructed objects never get destroyed: the image never returns.
void* __dso_handle = nullptr;
int __aeabi_atexit(void*, void (*)(void*), void*) { return 0; }
[[noreturn]] void __cxa_pure_virtual() {
  arcpilot::hal::mps2::semihost_write("FAULT pure virtual call\n");
  arcpilot::hal::mps2::semihost_exit(97);
}
}

// The HAL interfaces have virtual destructors, so every vtable names a deleting
// destructor and with it operator delete. Nothing is ever allocated, so reaching
// one is a fault; defining them keeps newlib's free() out of the link.
void operator delete(void*) noexcept {
  arcpilot::hal::mps2::semihost_write("FAULT operator delete\n");
  arcpilot::hal::mps2::semihost_exit(96);
}
void operator delete(void*, std::size_t) noexcept {
  arcpilot::hal::mps2::semihost_write("FAULT operator delete\n");
  arcpilot::hal::mps2::semihost_exit(96);
}

namespace {

// Exit codes for faults; the self-test uses 0..3 (docs/TARGET.md).
constexpr std::uint32_t kExitHardFault = 98;
constexpr std::uint32_t kExitUnexpectedIrq = 99;

volatile std::uint32_t& reg(std::uintptr_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }
constexpr std::uintptr_t kScbCpacr = 0xE000ED88;
constexpr std::uint32_t kCpacrCp10Cp11Full = 0xFu << 20;

void enable_fpu() {
  reg(kScbCpacr) = reg(kScbCpacr) | kCpacrCp10Cp11Full;
  asm volatile("dsb\n isb" ::: "memory");
}

using Vector = void (*)();
constexpr std::size_t kExternalIrqs = 32;  // AN386 interrupt lines

}  // namespace

extern "C" {

void Reset_Handler() {
  enable_fpu();  // before any code that may touch an FP register
  const std::uint32_t* src = __data_load;
  for (std::uint32_t* dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = __bss_start; dst < __bss_end;) *dst++ = 0;
  arcpilot::hal::mps2::stack_paint();
  for (const InitFn* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  arcpilot::hal::mps2::systick_start();
  const int code = arcpilot::target::image_main();
  arcpilot::hal::mps2::semihost_exit(static_cast<std::uint32_t>(code));
}

void SysTick_Handler() { arcpilot::hal::mps2::systick_wrap_isr(); }
void Uart0Rx_Handler() { arcpilot::hal::mps2::uart0().on_rx_irq(); }
void Uart0Tx_Handler() { arcpilot::hal::mps2::uart0().on_tx_irq(); }
void Timer0_Handler() { arcpilot::hal::mps2::wake_timer_isr(); }

// The watchdog's first stage: say so and return; the loop's next kick clears it,
// and if the loop is hung the second stage resets the system.
void Nmi_Handler() { arcpilot::hal::mps2::semihost_write("WATCHDOG first stage expired\n"); }

void HardFault_Handler() {
  arcpilot::hal::mps2::semihost_write("FAULT hard fault\n");
  arcpilot::hal::mps2::semihost_exit(kExitHardFault);
}

void Default_Handler() {
  arcpilot::hal::mps2::semihost_write("FAULT unexpected exception\n");
  arcpilot::hal::mps2::semihost_exit(kExitUnexpectedIrq);
}

}  // extern "C"

// Cortex-M vector table: initial stack pointer, then handlers (ARMv7-M ARM B1.5.3).
__attribute__((section(".vectors"), used)) const Vector g_vectors[16 + kExternalIrqs] = {
    reinterpret_cast<Vector>(__stack_top),
    Reset_Handler,
    Nmi_Handler,        // NMI: the watchdog's first stage
    HardFault_Handler,  // HardFault
    HardFault_Handler,  // MemManage (escalates when disabled)
    HardFault_Handler,  // BusFault
    HardFault_Handler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMonitor
    nullptr,
    Default_Handler,  // PendSV
    SysTick_Handler,
    Uart0Rx_Handler,  // IRQ 0: UART0 RX
    Uart0Tx_Handler,  // IRQ 1: UART0 TX
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Timer0_Handler,  // IRQ 8: APB timer 0, the wake tick
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
};
