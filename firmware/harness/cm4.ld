/* Cortex-M4 (STM32F405 on QEMU's netduinoplus2): flash at 0x08000000; RAM capped at 8 KB, the e-puck1's
 * budget, so a controller that would not fit there fails to link. */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 1024K
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 8K
}
STACK_SIZE = 2048;
_estack = ORIGIN(RAM) + LENGTH(RAM);
SECTIONS
{
    .text : { KEEP(*(.vectors)) *(.text*) *(.rodata*) } > FLASH
    _sidata = LOADADDR(.data);
    .data : { _sdata = .; *(.data*) _edata = .; } > RAM AT > FLASH
    .bss (NOLOAD) : { _sbss = .; *(.bss*) *(COMMON) _ebss = .; } > RAM
    ASSERT(_ebss + STACK_SIZE <= _estack, "controller RAM + stack exceed 8 KB")
}
