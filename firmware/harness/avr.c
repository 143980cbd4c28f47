/* ATmega2560 target (8 KB SRAM, 16-bit int, like the e-puck1's dsPIC) under simavr: UART0 output, Timer1
 * counting cycles / 8 around each control step, then sleep with interrupts off so simavr stops. */
#include <avr/io.h>
#include <avr/sleep.h>
#include <avr/interrupt.h>
#include <stdint.h>

void harness(uint32_t seed, uint32_t steps);

void putch(char c)
{
    while (!(UCSR0A & (1 << UDRE0))) {
    }
    UDR0 = (uint8_t)c;
}

void finish(int code)
{
    (void)code;
    cli();
    sleep_enable();
    sleep_cpu();
}

void cycles_begin(void) { TCNT1 = 0; }

uint32_t cycles_end(void) { return (uint32_t)TCNT1 * 8u; }

int main(void)
{
    UCSR0B = (1 << TXEN0);
    TCCR1A = 0;
    TCCR1B = (1 << CS11); /* clk / 8 */
    harness(HARNESS_SEED, HARNESS_STEPS);
    finish(0);
    return 0;
}
