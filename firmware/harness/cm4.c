/* Cortex-M4 target, bare metal under QEMU (netduinoplus2): a reset handler that sets up .data and .bss (the
 * vector table is in cm4_vectors.S), output and exit through semihosting. */
#include <stdint.h>

void harness(uint32_t seed, uint32_t steps);
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;

static int semihost(int op, void *arg)
{
    register int r0 __asm__("r0") = op;
    register void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void putch(char c) { semihost(0x03, &c); }

void finish(int code)
{
    uint32_t block[2];
    block[0] = 0x20026u; /* ADP_Stopped_ApplicationExit */
    block[1] = (uint32_t)code;
    semihost(0x20, block);
    for (;;) {
    }
}

void reset_handler(void)
{
    uint32_t *src = &_sidata, *dst = &_sdata;
    while (dst < &_edata) {
        *dst++ = *src++;
    }
    for (dst = &_sbss; dst < &_ebss; dst++) {
        *dst = 0;
    }
    harness(HARNESS_SEED, HARNESS_STEPS);
    finish(0);
}
