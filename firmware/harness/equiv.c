/* Equivalence harness: the generated tree fed a deterministic stream of Q12 inputs (xorshift32: values held
 * for 1-32 cycles, a quarter of them 0, a quarter 4096, the rest uniform; with HARNESS_EXTREME only 0 and 4096;
 * or, with HARNESS_TRACE, a trace recorded from simulated episodes).  Every cycle its outputs, the active
 * primitive, the wheel speeds in motor steps and the controller's whole state (HEVO_DIGEST) are folded into an
 * FNV-1a hash.  codegen/harness.py computes the same stream and hash with the Python fixed-point reference.  The same
 * source runs on the host, on the AVR (16-bit int) and on a Cortex-M4; each target supplies putch() and
 * finish(), and may define CYCLES_BEGIN / CYCLES_END to count the cycles of one control step. */
#include <stdint.h>
#include HEVO_H

void putch(char c);
void finish(int code);
#ifdef HARNESS_CYCLES
void cycles_begin(void);
uint32_t cycles_end(void);
#define CYCLES_BEGIN() cycles_begin()
#define CYCLES_END() cycles_end()
#else
#define CYCLES_BEGIN()
#define CYCLES_END() 0u
#endif

#ifdef HARNESS_STACK
/* The stack painted below the call to HEVO_STEP and read back after it: the deepest a control step reached,
 * its return address, libgcc's helpers and any interrupt taken meanwhile included (AVR only: SP). */
#include <avr/io.h>
#define STACK_PAINTED 1536u
#define STACK_PATTERN 0xA5u
static uint16_t stack_max;
static void __attribute__((noinline)) stack_paint(uint16_t sp0)
{
    uint8_t *p = (uint8_t *)(sp0 - STACK_PAINTED), *end = (uint8_t *)(SP - 8u); /* not this call's own frame */
    while (p < end) {
        *p++ = STACK_PATTERN;
    }
}
static void stack_read(uint16_t sp0)
{
    const uint8_t *p = (const uint8_t *)(sp0 - STACK_PAINTED);
    uint16_t depth;
    while (p < (const uint8_t *)sp0 && *p == STACK_PATTERN) {
        p++;
    }
    depth = (uint16_t)(sp0 - (uint16_t)p + 1u);
    if (depth > stack_max) {
        stack_max = depth;
    }
}
#define STACK_BEGIN() uint16_t sp0 = SP; stack_paint(sp0)
#define STACK_END() stack_read(sp0)
#else
#define STACK_BEGIN()
#define STACK_END()
#endif

#ifdef HARNESS_TRACE
#include "trace.h" /* TRACE_STEPS rows of HEVO_N Q12 inputs recorded from simulated episodes */
#endif

static uint32_t rng;
static uint32_t cycles_max;

static uint32_t xorshift(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng;
}

void HEVO_OFFLINE(uint8_t node) { (void)node; }

static void put_str(const char *s)
{
    while (*s) {
        putch(*s++);
    }
}

static void put_hex(uint32_t v)
{
    int8_t i;
    for (i = 7; i >= 0; i--) {
        putch("0123456789abcdef"[(v >> (4 * i)) & 0xFu]);
    }
}

static uint32_t fnv(uint32_t h, uint16_t v)
{
    h = (h ^ (v & 0xFFu)) * 16777619u;
    return (h ^ (v >> 8)) * 16777619u;
}

void harness(uint32_t seed, uint32_t steps)
{
    int16_t in[HEVO_N], out[3];
    uint8_t hold[HEVO_N];
    uint32_t h = 2166136261u, t;
    uint8_t i, leaf;
    rng = seed;
    HEVO_INIT();
    h = HEVO_TABLES(h, fnv);
    for (i = 0; i < HEVO_N; i++) {
        in[i] = 0;
        hold[i] = 0;
    }
    for (t = 0; t < steps; t++) {
        uint32_t c;
        for (i = 0; i < HEVO_N; i++) {
#ifdef HARNESS_TRACE
            in[i] = TRACE_READ(TRACE[t % TRACE_STEPS][i]);
            (void)hold;
#else
            if (hold[i] == 0) {
                uint32_t mode = xorshift() & 3u;
#ifdef HARNESS_EXTREME
                mode &= 1u; /* only the saturated ends: 0 and 4096 */
#endif
                in[i] = mode == 0u ? 0 : (mode == 1u ? 4096 : (int16_t)(xorshift() % 4097u));
                hold[i] = (uint8_t)(1u + (xorshift() & 31u));
            }
            hold[i]--;
#endif
        }
        {
            STACK_BEGIN();
            CYCLES_BEGIN();
            leaf = HEVO_STEP(in, out);
            c = CYCLES_END();
            STACK_END();
        }
        if (c > cycles_max) {
            cycles_max = c;
        }
        h = fnv(h, (uint16_t)out[0]);
        h = fnv(h, (uint16_t)out[1]);
        h = fnv(h, (uint16_t)out[2]);
        h = fnv(h, leaf);
        h = fnv(h, (uint16_t)HEVO_SPS(out[0]));
        h = fnv(h, (uint16_t)HEVO_SPS(out[1]));
        h = HEVO_DIGEST(h, fnv);
        {   /* the input side: one random calibrated IR reading and one ambient reading per side */
            int16_t raw = (int16_t)(xorshift() % 4200u), amb0 = (int16_t)(3000u + xorshift() % 1096u);
            int16_t amb1 = (int16_t)(3900u + xorshift() % 100u);
            h = fnv(h, (uint16_t)HEVO_IR(raw));
            h = fnv(h, (uint16_t)HEVO_FLASH(0, amb0));
            h = fnv(h, (uint16_t)HEVO_FLASH(1, amb1));
        }
        if ((t + 1u) % 1000u == 0u) {
            put_hex(t + 1u);
            putch(' ');
            put_hex(h);
            putch('\n');
        }
    }
    put_str("hash ");
    put_hex(h);
    put_str(" cycles ");
    put_hex(cycles_max);
#ifdef HARNESS_STACK
    put_str(" stack ");
    put_hex(stack_max);
#endif
    putch('\n');
}
