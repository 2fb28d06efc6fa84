/* STM32G474xE (512 KiB flash, 128 KiB SRAM), RM0440 memory map.
 *
 * Flash, dual-bank mode (the factory default, FLASH_OPTR.DBANK = 1): bank 1 at 0x08000000 and
 * bank 2 at 0x08040000, 256 KiB each, 2 KiB pages. The code lives in bank 1; the last two
 * pages of bank 2 hold the two copies of the parameter block. Erasing or programming a bank-2
 * page then never stalls the code fetches of bank 1 (read-while-write), so the control tick
 * keeps its timing while parameters are saved. The rest of bank 2 is unused.
 *
 * SRAM: SRAM1 (80 KiB) at 0x20000000, SRAM2 (16 KiB) at 0x20014000 and the CCM SRAM (32 KiB,
 * also at 0x10000000) aliased at 0x20018000 form one contiguous 128 KiB; the main stack sits
 * at its top (in CCM SRAM: zero wait states, not shared with DMA). */
ENTRY(reset_handler)

MEMORY
{
  FLASH    (rx)  : ORIGIN = 0x08000000, LENGTH = 256K
  PARAMS   (r)   : ORIGIN = 0x0807F000, LENGTH = 4K
  RAM      (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

/* Main stack: every interrupt path's worst case is checked against this by ctest
   (board.stm32g474.stack, tools/stack_usage.py), so its size is one number in one place. */
_main_stack_bytes = 4096;

_parameter_page_a = ORIGIN(PARAMS);
_parameter_page_b = ORIGIN(PARAMS) + 2K;

SECTIONS
{
  .vectors : {
    KEEP(*(.vectors))
  } > FLASH

  .text : {
    *(.text*)
    *(.rodata*)
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx : {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .init_array : {
    . = ALIGN(4);
    _init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    _init_array_end = .;
  } > FLASH

  .data : {
    . = ALIGN(4);
    _data_start = .;
    *(.data*)
    . = ALIGN(4);
    _data_end = .;
  } > RAM AT > FLASH
  _data_load = LOADADDR(.data);

  .bss (NOLOAD) : {
    . = ALIGN(4);
    _bss_start = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    _bss_end = .;
  } > RAM

  /* Kept across a reset (not zeroed): the last fault's record for post-mortem reading. */
  .noinit (NOLOAD) : {
    . = ALIGN(4);
    *(.noinit*)
    . = ALIGN(4);
  } > RAM

  _static_ram_end = .;

  /* The main stack at the top of RAM (the CCM SRAM part). The RAM between the static data and
     the stack stays unused: there is no heap. */
  .stack (ORIGIN(RAM) + LENGTH(RAM) - _main_stack_bytes) (NOLOAD) : {
    _stack_bottom = .;
    . = . + _main_stack_bytes;
    _stack_top = .;
  } > RAM
}

ASSERT(_static_ram_end <= _stack_bottom, "RAM overflow: static data and the main stack exceed 128 KiB")
ASSERT(_stack_top == ORIGIN(RAM) + LENGTH(RAM), "the main stack must end at the top of RAM")
