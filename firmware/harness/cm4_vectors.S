/* The Cortex-M4 vector table: initial stack pointer and the reset handler (cm4.c). */
    .syntax unified
    .section .vectors, "a"
    .word _estack
    .word reset_handler
