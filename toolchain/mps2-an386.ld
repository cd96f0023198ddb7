/* arcpilot firmware image for MPS2-AN386 (Cortex-M4F) as qemu-system-arm models it:
 * ZBT SSRAM1 (4 MiB at 0x00000000) stands in for flash, ZBT SSRAM2/3 (4 MiB at
 * 0x20000000) is data RAM. docs/TARGET.md has the map and the reasons.
 *
 * Flash is laid out like a part with 128 KiB erase sectors (STM32F4-style from
 * 0x20000): code in the first 128 KiB, the weight blob in its own sectors so that a
 * new blob replaces them without touching code. The self-test vectors (.golden)
 * live outside the 512 KiB product flash: they are a test fixture, not firmware.
 * Each patchable section has its own program header so that a patch that changes
 * its size (objcopy --update-section) rewrites only that segment. */

ENTRY(Reset_Handler)

MEMORY
{
  CODE    (rx)  : ORIGIN = 0x00000000, LENGTH = 128K
  WEIGHTS (r)   : ORIGIN = 0x00020000, LENGTH = 256K
  SPARE   (r)   : ORIGIN = 0x00060000, LENGTH = 128K
  GOLDEN  (r)   : ORIGIN = 0x00100000, LENGTH = 512K
  RAM     (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

/* Product flash (budgeted by `arcpilot budget`): CODE + WEIGHTS + SPARE. */
__flash_start = ORIGIN(CODE);
__flash_size = 512K;
__weights_window_start = ORIGIN(WEIGHTS);
__weights_window_size = LENGTH(WEIGHTS);
__golden_window_start = ORIGIN(GOLDEN);
__golden_window_size = LENGTH(GOLDEN);
__stack_size = 4K;

PHDRS
{
  text    PT_LOAD;
  data    PT_LOAD;
  bss     PT_LOAD;  /* its own: .data's segment loads from CODE, .bss has no load image */
  stack   PT_LOAD;
  weights PT_LOAD;
  golden  PT_LOAD;
}

SECTIONS
{
  .vectors : ALIGN(128)
  {
    KEEP(*(.vectors))
  } > CODE :text

  .text :
  {
    *(.text .text.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
  } > CODE :text

  .rodata : ALIGN(4)
  {
    *(.rodata .rodata.*)
  } > CODE :text

  .ARM.exidx : ALIGN(4)
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > CODE :text

  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > CODE :text

  /* The stack sits at the bottom of RAM: an overflow runs off the end of RAM
   * instead of silently corrupting .data/.bss. Painted at reset (see startup). */
  .stack (NOLOAD) : ALIGN(8)
  {
    __stack_bottom = .;
    . += __stack_size;
    __stack_top = .;
  } > RAM :stack

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > CODE :data
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : AT(ADDR(.bss)) ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM :bss

  /* The weight blob: its contents are the blob itself, replaced by
   * `arcpilot blob flash` without relinking. Start is sector- and 16-byte aligned. */
  .weights ORIGIN(WEIGHTS) :
  {
    KEEP(*(.weights))
  } > WEIGHTS :weights

  /* Golden sensor sequences for the self-test, patched in the same way. */
  .golden ORIGIN(GOLDEN) :
  {
    KEEP(*(.golden))
  } > GOLDEN :golden

}

ASSERT(__data_load + (__data_end - __data_start) <= ORIGIN(WEIGHTS),
       "code + .data load image overlaps the .weights sectors")
ASSERT(__weights_window_start % 16 == 0, ".weights must start 16-byte aligned")
ASSERT(__weights_window_start % 0x20000 == 0, ".weights must start on an erase sector")
ASSERT(__stack_bottom % 8 == 0, "stack must be 8-byte aligned")
