/* Bare-metal Cortex-M4 start-up for footprint builds: .data and .bss set up, then main(). */
#include <stdint.h>

int main(void);
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss;

void reset_handler(void)
{
    uint32_t *src = &_sidata, *dst = &_sdata;
    while (dst < &_edata) {
        *dst++ = *src++;
    }
    for (dst = &_sbss; dst < &_ebss; dst++) {
        *dst = 0;
    }
    (void)main();
    for (;;) {
    }
}
