/* A minimal Cortex-M4F memory map (1 MiB flash, 128 KiB RAM, as an
 * STM32F4): the vector table first, code and constants in flash, .data
 * copied to RAM by Reset_Handler (startup.c), .bss zeroed there. */
MEMORY {
  FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 128K
}
ENTRY(Reset_Handler)
_stack_top = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS {
  .vectors : { KEEP(*(.vectors)) } > FLASH
  .text : { *(.text .text.*) *(.rodata .rodata.*) } > FLASH
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
  .init_array : { KEEP(*(.init_array*)) } > FLASH
  _data_load = LOADADDR(.data);
  .data : { _data_start = .; *(.data .data.*) _data_end = .; } > RAM AT > FLASH
  .bss (NOLOAD) : { _bss_start = .; *(.bss .bss.* COMMON) _bss_end = .; } > RAM
  /* The heap's start for newlib's sbrk, should anything pull malloc: the
   * image then links and the symbol check names what pulled it. */
  PROVIDE(end = .);
}
