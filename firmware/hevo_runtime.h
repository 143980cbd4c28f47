/* hevo_runtime.h — the controller runtime: one control cycle of any hevo tree, walked from its tables.
 *
 * Written by hand, once; `hevo export` generates only data (hevo_TREE.c: the tables, the sizes and the
 * formats as #defines, taken from hevo/controller/fixed.py and hevo/epuck.py) and includes this file at its end, so
 * the compiler sees the tables as constants.  It computes exactly what hevo/controller/fixed_nb.py computes (the
 * equivalence harness checks it bit for bit on host, AVR and Cortex-M4): an arbitrator steps its CTRNN, then
 * hands control to the child whose output pre-activation u was highest at the previous cycle (the first
 * maximum); a newly chosen child is reset with its subtree (its output accumulators keep their values where
 * the arbitrator's F_KEEP says so, as JBotEvolver's networks did); a locking behaviour holds its parent's choice
 * until its script ends.  Every product is widened before it is formed (16-bit int on the e-puck1), right shifts round and are
 * arithmetic, as gcc, avr-gcc and XC16 make them.  No malloc, no float, no libc.
 *
 * The includer defines, before including it:
 *   formats    Q_X, Q_W, Q_RATE, Q_Y, Y_SAT, LUT_MIN, LUT_SHIFT, LUT_SIZE, JBOT, STEPS_PER_COMMAND
 *   kinds      KIND_ARBITRATOR, KIND_PREPROGRAMMED, PP_LINEAR, PP_OFFLINE, PP_STEER; the node-table columns F_*
 *              and FCOLS
 *   sizes      N_NODES, N_LINKS, N_PARAMS, N_RATES, N_HIDDEN, N_OUT, N_ISTATE, MAX_IN, MAX_HIDDEN
 *   tables     NODES[N_NODES][FCOLS], LINKS, PARAMS, RATES, LUT and RESET_Z (each hidden neuron's output after
 *              a reset), declared HEVO_CONST (this file defines it)
 *   inputs     IR_FLOOR, IR_TOP, IR_SEGMENTS and IR_HI16, IR_LO16, IR_V0, IR_SLOPE; FLASH_THRESHOLD,
 *              FLASH_LATCH, BASELINE_SHIFT
 *   names      the public names of controller.h (hevo_init, hevo_step, ...), mapped to the tree's prefix
 */
#ifndef HEVO_RUNTIME_H
#define HEVO_RUNTIME_H

#ifdef __AVR__
#include <avr/pgmspace.h>
#define RD16(a) ((int16_t)pgm_read_word(&(a)))
#define RDU16(a) ((uint16_t)pgm_read_word(&(a)))
#define RD32(a) ((int32_t)pgm_read_dword(&(a)))
#define RDP16(p) ((int16_t)pgm_read_word(p)) /* through a pointer into a table */
#else
#define RD16(a) ((int16_t)(a))
#define RDU16(a) ((uint16_t)(a))
#define RD32(a) ((int32_t)(a))
#define RDP16(p) (*(p))
#endif

#define ONE ((int32_t)1 << Q_X)
/* (v + 2^(s-1)) >> s with a constant s: a macro, so the shift is constant where it is formed (a variable
 * 32-bit shift is a loop on the AVR) */
#define RSHIFT_ROUND(v, s) (((v) + ((int32_t)1 << ((s) - 1))) >> (s))
#define NODE(n, col) RD16(NODES[(n)][(col)])

static int32_t y[N_HIDDEN > 0 ? N_HIDDEN : 1];  /* hidden state, Q_Y */
static int16_t z[N_HIDDEN > 0 ? N_HIDDEN : 1];  /* sigma(y + b), Q_X */
static int16_t o[N_OUT > 0 ? N_OUT : 1];        /* outputs, Q_X */
static int32_t u[N_OUT > 0 ? N_OUT : 1];        /* output pre-activations, Q_X */
static int16_t ist[N_ISTATE];                   /* [0] the lock; then each arbitrator's choice, each script's
                                                   segment and cycle */

static int32_t sat(int32_t v, int32_t lo, int32_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* The logistic function from its table over [-8, 8), interpolated linearly; saturated beyond.  The
 * interpolation is a 16 x 16-bit product (the table's steps and the fraction are small). */
static int16_t sigma(int32_t x)
{
    int32_t v = x - LUT_MIN;
    int16_t i, lo, frac;
    if (v <= 0) {
        return RD16(LUT[0]);
    }
    if (v >= (int32_t)(LUT_SIZE - 1) << LUT_SHIFT) {
        return RD16(LUT[LUT_SIZE - 1]);
    }
    i = (int16_t)(v >> LUT_SHIFT);
    frac = (int16_t)(v & (((int32_t)1 << LUT_SHIFT) - 1));
    lo = RD16(LUT[i]);
    return (int16_t)(lo + RSHIFT_ROUND((int32_t)(int16_t)(RD16(LUT[i + 1]) - lo) * frac, LUT_SHIFT));
}

/* rate * delta >> Q_RATE, rounded, without a 64-bit product: delta = hi * 2^16 + lo (lo unsigned), and
 * rate * hi * 2^16 is a multiple of 2^Q_RATE, so only rate * lo is rounded.  Equal to the 64-bit form while
 * |delta| < 2^30, which the saturated y (|y| <= Y_SAT) and the proved accumulator bound keep. */
static int32_t rate_times(uint16_t rate, int32_t delta)
{
    int16_t hi = (int16_t)(delta >> 16);
    uint16_t lo = (uint16_t)((uint32_t)delta & 0xFFFFu);
    int32_t whole = (int32_t)rate * hi * ((int32_t)1 << (16 - Q_RATE));
    uint32_t part = ((uint32_t)rate * lo + ((uint32_t)1 << (Q_RATE - 1))) >> Q_RATE;
    return whole + (int32_t)part;
}

/* sum of w[j] * x[j] over n terms, w in a table, x in RAM: one tight loop, its pointers in registers */
static int32_t dot(const int16_t *w, const int16_t *x, int16_t n)
{
    int32_t acc = 0;
    for (; n >= 2; n -= 2) { /* two terms a turn: the loop's own cost halved */
        acc += (int32_t)RDP16(w) * x[0];
        acc += (int32_t)RDP16(w + 1) * x[1];
        w += 2;
        x += 2;
    }
    if (n > 0) {
        acc += (int32_t)RDP16(w) * x[0];
    }
    return acc;
}

/* Node n to its start state.  keep_outputs: the output accumulators keep their values, as JBotEvolver resets
 * a re-selected network (its hidden states only); a sample starts from zero. */
static void reset_node(int16_t n, int16_t keep_outputs)
{
    int16_t b = NODE(n, F_NHID), c = NODE(n, F_NOUT), h0 = NODE(n, F_HOFF), o0 = NODE(n, F_OOFF), i;
    if (NODE(n, F_KIND) == KIND_PREPROGRAMMED) {
        if (NODE(n, F_PP) == PP_STEER && keep_outputs) {
            return; /* its last reading, kept through the sample as JBotEvolver's behaviour keeps it */
        }
        ist[NODE(n, F_ISTATE)] = 0;
        ist[NODE(n, F_ISTATE) + 1] = 0;
        return;
    }
    for (i = 0; i < b; i++) {
        y[h0 + i] = 0;
        z[h0 + i] = RD16(RESET_Z[h0 + i]); /* sigma(bias), computed when the tree was generated */
    }
    for (i = 0; i < c && !keep_outputs; i++) {
        o[o0 + i] = 0;
        u[o0 + i] = 0;
    }
    if (NODE(n, F_KIND) == KIND_ARBITRATOR) {
        ist[NODE(n, F_ISTATE)] = -1;
    }
}

static void reset_subtree(int16_t n, int16_t keep_outputs)
{
    int16_t m, end = NODE(n, F_END);
    for (m = n; m < end; m++) {
        reset_node(m, keep_outputs);
    }
}

void hevo_init(void)
{
    reset_subtree(0, 0);
    ist[0] = -1;
}

/* One CTRNN step of node n: its parameters in PARAMS from F_PARAM are the input weights (b x a), the hidden
 * weights (b x b), the hidden biases (b), the output weights (c x b) and the output biases (c). */
static void step_ctrnn(int16_t n, const int16_t *in)
{
    int16_t a = NODE(n, F_NIN), b = NODE(n, F_NHID), c = NODE(n, F_NOUT);
    int16_t h0 = NODE(n, F_HOFF), o0 = NODE(n, F_OOFF), i0 = NODE(n, F_IN), i, j;
    const int16_t *w = &PARAMS[NODE(n, F_PARAM)]; /* walks the parameters in their order */
    const int16_t *bias, *obias;
    int16_t x[MAX_IN > 0 ? MAX_IN : 1];
    int32_t ny[MAX_HIDDEN > 0 ? MAX_HIDDEN : 1];
    ny[0] = 0; /* avr-gcc 5 cannot see that the loop below sets ny before use when the array has one entry */
    for (j = 0; j < a; j++) {
        x[j] = in[RD16(LINKS[i0 + j])];
    }
    for (i = 0; i < b; i++) {
        ny[i] = dot(w, x, a);
        w += a;
    }
    for (i = 0; i < b; i++) {
        int32_t acc = ny[i] + dot(w, &z[h0], b), delta;
        w += b;
        delta = RSHIFT_ROUND(acc, Q_W + Q_X - Q_Y) - y[h0 + i];
        ny[i] = sat(y[h0 + i] + rate_times(RDU16(RATES[h0 + i]), delta), -Y_SAT, Y_SAT);
    }
    bias = w;
    w += b;
    obias = w + c * b;
    for (i = 0; i < b; i++) {
        y[h0 + i] = ny[i];
        z[h0 + i] = sigma(RSHIFT_ROUND(ny[i], Q_Y - Q_X) + (int32_t)RDP16(bias + i) * 2);
    }
    for (i = 0; i < c; i++) {
        int32_t acc = (int32_t)RDP16(obias + i) * ONE;
#if JBOT
        acc += (int32_t)o[o0 + i] * ((int32_t)1 << Q_W);
#endif
        acc += dot(w, &z[h0], b);
        w += b;
        u[o0 + i] = RSHIFT_ROUND(acc, Q_W);
        o[o0 + i] = sigma(u[o0 + i]);
    }
}

/* A preprogrammed primitive: a linear map of its inputs, the offline hook, or a script of (left, right,
 * cycles) segments, which a locking behaviour holds control through. */
static void step_preprogrammed(int16_t n, const int16_t *in, int16_t *out)
{
    int16_t p0 = NODE(n, F_PARAM), pp = NODE(n, F_PP), s, seg, q;
    out[2] = 0;
    if (pp == PP_LINEAR) {
        int16_t a = NODE(n, F_NIN), i0 = NODE(n, F_IN), j;
        int32_t l = (int32_t)RD16(PARAMS[p0]) * ONE, r = (int32_t)RD16(PARAMS[p0 + 1]) * ONE;
        for (j = 0; j < a; j++) {
            int32_t v = in[RD16(LINKS[i0 + j])];
            l += (int32_t)RD16(PARAMS[p0 + 2 + j]) * v;
            r += (int32_t)RD16(PARAMS[p0 + 2 + a + j]) * v;
        }
        out[0] = (int16_t)sat(RSHIFT_ROUND(l, Q_W), 0, ONE);
        out[1] = (int16_t)sat(RSHIFT_ROUND(r, Q_W), 0, ONE);
        return;
    }
    if (pp == PP_OFFLINE) {
        out[0] = (int16_t)(ONE / 2);
        out[1] = (int16_t)(ONE / 2);
        hevo_offline((uint8_t)n);
        return;
    }
    if (pp == PP_STEER) {
        /* JBotEvolver's corridor rule (hevo/controller/program.py steer): full speed, one wheel slowed, from
         * the right and left lateral readings and the last one kept in ist */
        int16_t i0 = NODE(n, F_IN), right = in[RD16(LINKS[i0])], left = in[RD16(LINKS[i0 + 1])];
        int16_t near = RD16(PARAMS[p0 + 2]), slow = 0;
        s = NODE(n, F_ISTATE);
        if (ist[s] == 0) {
            if (left > right) {
                ist[s] = left;
            }
            if (right > left) {
                ist[s] = right;
            }
        }
        if (left > right && left > near) {
            slow = 1;
        } else if (right > left && right > near) {
            slow = -1;
        } else if (left > right) {
            slow = ist[s] < left ? 1 : -1;
            ist[s] = left;
        } else if (right > left) {
            slow = ist[s] < right ? -1 : 1;
            ist[s] = right;
        }
        out[0] = RD16(PARAMS[slow < 0 ? p0 + 1 : p0]);
        out[1] = RD16(PARAMS[slow > 0 ? p0 + 1 : p0]);
        return;
    }
    s = NODE(n, F_ISTATE);
    seg = ist[s];
    q = (int16_t)(p0 + 1 + 3 * seg);
    out[0] = RD16(PARAMS[q]);
    out[1] = RD16(PARAMS[q + 1]);
    if (NODE(n, F_LOCKING)) {
        ist[0] = n;
    }
    ist[s + 1]++;
    if (ist[s + 1] >= RD16(PARAMS[q + 2])) {
        ist[s] = (int16_t)(seg + 1);
        ist[s + 1] = 0;
        if (ist[s] >= RD16(PARAMS[p0])) {
            ist[s] = 0;
            if (ist[0] == n) {
                ist[0] = -1;
            }
        }
    }
}

uint8_t hevo_step(const int16_t in_q12[HEVO_N_SENSORS], int16_t out_q12[3])
{
    int16_t n = 0;
    for (;;) {
        int16_t kind = NODE(n, F_KIND);
        if (kind == KIND_ARBITRATOR) {
            int16_t c = NODE(n, F_NOUT), o0 = NODE(n, F_OOFF), slot = NODE(n, F_ISTATE), choice = 0, i, child;
            /* held only while its own current child is the behaviour holding the lock (JBotEvolver's rule) */
            if (ist[0] >= 0 && ist[slot] >= 0 && RD16(LINKS[NODE(n, F_CHILD) + ist[slot]]) == ist[0]) {
                choice = ist[slot];
            } else {
                int32_t best = u[o0];
                for (i = 1; i < c; i++) {
                    if (u[o0 + i] > best) {
                        best = u[o0 + i];
                        choice = i;
                    }
                }
            }
            step_ctrnn(n, in_q12);
            child = RD16(LINKS[NODE(n, F_CHILD) + choice]);
            if (choice != ist[slot]) {
                reset_subtree(child, NODE(n, F_KEEP));
                ist[slot] = choice;
                ist[0] = -1; /* a lock held below the child left is abandoned with it */
            }
            n = child;
        } else if (kind == KIND_PREPROGRAMMED) {
            step_preprogrammed(n, in_q12, out_q12);
            return (uint8_t)n;
        } else {
            int16_t o0 = NODE(n, F_OOFF);
            step_ctrnn(n, in_q12);
            out_q12[0] = o[o0];
            out_q12[1] = o[o0 + 1];
            out_q12[2] = NODE(n, F_NOUT) > 2 ? o[o0 + 2] : 0;
            return (uint8_t)n;
        }
    }
}

int16_t hevo_steps_per_s(int16_t command_q12)
{
    return (int16_t)RSHIFT_ROUND(((int32_t)command_q12 - ONE / 2) * (int32_t)STEPS_PER_COMMAND, 16);
}

/* ---- inputs: a calibrated IR reading through the inverted IR table, and the flash detectors */
int16_t hevo_ir_input(int16_t calibrated)
{
    int32_t r16;
    int16_t i;
    if (calibrated <= IR_FLOOR) {
        return 0;
    }
    if (calibrated >= IR_TOP) {
        return (int16_t)ONE;
    }
    r16 = (int32_t)calibrated * 16;
    for (i = 0; i < IR_SEGMENTS; i++) {
        int32_t hi = (int32_t)RDU16(IR_HI16[i]);
        if ((int32_t)RDU16(IR_LO16[i]) <= r16 && r16 <= hi) {
            return (int16_t)sat(RD16(IR_V0[i]) - (((hi - r16) * RD32(IR_SLOPE[i])) >> 20), 0, ONE);
        }
    }
    return 0;
}

static int32_t baseline16[2] = { -1, -1 };
static int16_t latch[2];

int16_t hevo_flash(uint8_t side, int16_t ambient)
{
    if (baseline16[side] < 0) {
        baseline16[side] = (int32_t)ambient * 16;
    }
    if (latch[side] == 0 && (baseline16[side] >> 4) - ambient > FLASH_THRESHOLD) {
        latch[side] = FLASH_LATCH;
    }
    baseline16[side] += ((int32_t)ambient * 16 - baseline16[side]) >> BASELINE_SHIFT;
    if (latch[side] > 0) {
        latch[side]--;
        return (int16_t)ONE;
    }
    return 0;
}

#ifdef HEVO_STATE_DIGEST
/* Every word of the controller's state (hidden y and z, outputs o and u, the arbitrators' choices and the
 * locks and scripts) folded into h: the equivalence harness hashes it each cycle; the firmware leaves it out. */
uint32_t hevo_state_digest(uint32_t h, uint32_t (*fold)(uint32_t, uint16_t))
{
    uint16_t i;
    for (i = 0; i < N_HIDDEN; i++) {
        h = fold(h, (uint16_t)((uint32_t)y[i] & 0xFFFFu));
        h = fold(h, (uint16_t)((uint32_t)y[i] >> 16));
        h = fold(h, (uint16_t)z[i]);
    }
    for (i = 0; i < N_OUT; i++) {
        h = fold(h, (uint16_t)o[i]);
        h = fold(h, (uint16_t)((uint32_t)u[i] & 0xFFFFu));
        h = fold(h, (uint16_t)((uint32_t)u[i] >> 16));
    }
    for (i = 0; i < N_ISTATE; i++) {
        h = fold(h, (uint16_t)ist[i]);
    }
    return h;
}

/* Every entry of the tables in flash, in order: the harness folds them in once, so that an entry no stream
 * reaches (a preprogrammed node's unused column, a flat end of the sigmoid table) is compared too. */
uint32_t hevo_table_digest(uint32_t h, uint32_t (*fold)(uint32_t, uint16_t))
{
    uint16_t i, j;
    for (i = 0; i < N_NODES; i++) {
        for (j = 0; j < FCOLS; j++) {
            h = fold(h, (uint16_t)RD16(NODES[i][j]));
        }
    }
    for (i = 0; i < N_LINKS; i++) {
        h = fold(h, (uint16_t)RD16(LINKS[i]));
    }
    for (i = 0; i < N_PARAMS; i++) {
        h = fold(h, (uint16_t)RD16(PARAMS[i]));
    }
    for (i = 0; i < N_RATES; i++) {
        h = fold(h, RDU16(RATES[i]));
    }
    for (i = 0; i < LUT_SIZE; i++) {
        h = fold(h, (uint16_t)RD16(LUT[i]));
    }
    for (i = 0; i < N_HIDDEN; i++) {
        h = fold(h, (uint16_t)RD16(RESET_Z[i]));
    }
    return h;
}
#endif

#endif
