/* Linker script of the Cortex-M4F port: 1 MB flash, 128 KB SRAM.
 *
 * Flash at 0x00000000 is where an STM32F4 aliases its flash when booting
 * from it (link at 0x08000000 to run from the non-aliased address) and where
 * the MPS2-AN386 has its code memory; SRAM at 0x20000000 on both.
 *
 * No heap: there is no heap region, no end/_end symbol to start one, and
 * nothing defines _sbrk (no libnosys), so a malloc that is reachable from the
 * image fails the link on newlib's undefined _sbrk. (Archive members that
 * only unreachable code refers to, like the LCM *_copy functions, are loaded
 * and then dropped by --gc-sections: fw.map lists them under "Discarded input
 * sections"; tools/build-cortex-m4.sh checks the image's symbol table.)
 */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

/* Reserved for the main stack at the top of RAM (exceptions use it too).
 * 2.5 KiB: the painted high-water mark is 1 872 B in fw-selftest.elf (init,
 * 1000 ticks, a go_to and a stop; tools/build-cortex-m4.sh prints it) and
 * 1 768 B in the PIL runs (default, slip_gross 75 s, goto_combined,
 * params_persist_power_loss), so 2 560 B keeps 688 B (36.8 % over the
 * deepest mark, at least 25 % by issue 13's rule) for what neither reaches
 * (an exception frame, a deeper command path). It was 3 584 B while
 * Firmware::init was inlined into main (1 KiB frame under every tick). */
__stack_size = DEFINED(__stack_size) ? __stack_size : 2560;

SECTIONS
{
  .isr_vector ORIGIN(FLASH) :
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* Static constructors, walked by Reset_Handler. */
  .preinit_array :
  {
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
  } > FLASH
  .init_array :
  {
    __init_array_start = .;
    KEEP(*(SORT_BY_INIT_PRIORITY(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  /* Unwind index: empty unless something was built with unwind tables (the
   * firmware is not: -fno-exceptions); kept in flash if present. */
  .ARM.exidx :
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  __stack_limit = __stack_top - __stack_size;

  /* Destructors never run (the image never exits). */
  /DISCARD/ :
  {
    *(.fini_array .fini_array.*)
  }
}

ASSERT(__bss_end <= __stack_limit, "RAM overflow: .data + .bss leave less than __stack_size for the stack")
