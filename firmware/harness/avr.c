/* ATmega2560 target (8 KB SRAM, 16-bit int, like the e-puck1's dsPIC) under simavr: UART0 output, Timer1
 * counting cycles / 8 around each control step (its overflows counted too, so a step longer than 524 288
 * cycles is measured, not wrapped), then sleep with interrupts off so simavr stops. */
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

static volatile uint16_t overflows;

ISR(TIMER1_OVF_vect) { overflows++; }

void cycles_begin(void)
{
    cli();
    TCNT1 = 0;
    TIFR1 = (1 << TOV1);
    overflows = 0;
    sei();
}

uint32_t cycles_end(void)
{
    uint16_t t, n;
    cli();
    t = TCNT1;
    n = overflows;
    if ((TIFR1 & (1 << TOV1)) && t < 0x8000u) { /* it overflowed before t was read, not yet serviced */
        n++;
    }
    sei();
    return ((uint32_t)n * 65536u + t) * 8u;
}

int main(void)
{
    UCSR0B = (1 << TXEN0);
    TCCR1A = 0;
    TCCR1B = (1 << CS11); /* clk / 8 */
    TIMSK1 = (1 << TOIE1);
    harness(HARNESS_SEED, HARNESS_STEPS);
    finish(0);
    return 0;
}
