/* test_elm_forward_raw.c - the int8 hidden-layer kernels (firmware/elm_forward.h)
 * on raw weights, not a network's: every kernel this CPU can run (and the
 * Cortex-M4F's SMLAD kernel, in C here) gives the bits of the definition,
 * z(n) = (float)(sum_k q(n, k) X(k)) * step 2^-27 with the sum in int64,
 * for every int8 weight (-128 too: SXTB16 and the shifts sign-extend every
 * byte), shapes that hit each remainder loop (odd taps, 1 to 20 blocks of 16
 * units, the most taps), and the extreme sums (all weights +-127 or -128
 * against the clamp, or against inputs whose low limb is -2^14: the 32-bit
 * lanes' bound).  Each buffer lies flush against an inaccessible page, before
 * it or after it: a kernel that reads or writes one element outside its
 * arguments fails.  The float form's kernel likewise, against sums in input
 * order. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "elm.h"
#include "elm_forward.h"
#include "guard_pages.h"

#define MAX_TAPS ELM_MAX_TAPS
#define MAX_NPAD ELM_HIDDEN_PAD

static uint32_t lcg(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

/* where q(n, 4 t + i) lies (elm_forward.h's two layouts) */
static long q_index(int n, int t, int i, int taps, int npad)
{
#ifdef ELM_INT8_TAP_MAJOR
    (void)taps;
    return (((long)t * npad) + n) * 4 + i;
#else
    (void)npad;
    return (long)n * 4 * taps + 4 * t + i;
#endif
}

/* X of the definition, written out: NaN -> 0, clamp to +-ELM_X_LIMIT, truncate x 2^27 */
static int64_t x_fixed(float x)
{
    double d = isnan(x) ? 0.0 : (double)x;
    d = d > ELM_X_LIMIT ? ELM_X_LIMIT : d < -ELM_X_LIMIT ? -ELM_X_LIMIT : d;
    return (int64_t)trunc(d * 134217728.0);
}

static void reference(const int8_t *w, const float *x, int taps, int npad, float step, float *z)
{
    for (int n = 0; n < npad; n++) {
        int64_t acc = 0;
        for (int t = 0; t < taps; t++)
            for (int i = 0; i < 4; i++)
                acc += (int64_t)w[q_index(n, t, i, taps, npad)] * x_fixed(x[4 * t + i]);
        z[n] = (float)((double)acc * (double)step / 134217728.0);
    }
}

/* the kernels to try: the portable one, the SMLAD one, each available x86 one */
enum { K_DSP16 = HYQ_KERNEL_COUNT, K_ALL };

static int runnable(int k)
{
#ifdef ELM_INT8_TAP_MAJOR
    if (k == K_DSP16)
        return 1;
#else
    if (k == K_DSP16)
        return 0;
#endif
    return hyq_kernel_available((hyq_kernel_t)k);
}

static void run(int k, const int8_t *w, const int32_t *qsum, const float *x, int taps, int npad,
                float step, float *z, int where)
{
#ifdef ELM_INT8_TAP_MAJOR
    if (k == K_DSP16) {
        /* gcc 12's vectorised code of this kernel's C (-fvect-cost-model=dynamic) loads 8 bytes
         * from the row of the tap after the last (this test found it: docs/verification.md,
         * "Mutation testing"); on the Cortex-M4F the kernel is the SMLAD instructions.  Its
         * weights get one tap's row more here, the guard page before them or after that row. */
        const size_t bytes = (size_t)taps * (size_t)npad * 4;
        guard_t g;
        uint8_t *map = guard_alloc(&g, bytes + (size_t)npad * 4, where);
        assert_non_null(map);
        int8_t *padded = (int8_t *)map;
        memcpy(padded, w, bytes);
        elm_forward_int8_dsp16(padded, x, taps, npad, step, z);
        guard_free(&g);
        return;
    }
#endif
    elm_forward_int8((hyq_kernel_t)k, w, qsum, x, taps, npad, step, z);
}

typedef struct {
    guard_t gw, gx, gz, gq;
    int8_t *w;
    float *x, *z;
    int32_t *qsum;
} bufs_t;

static void bufs_alloc(bufs_t *b, int taps, int npad, int where)
{
    b->w = guard_alloc(&b->gw, (size_t)taps * (size_t)npad * 4, where);
    b->x = guard_alloc(&b->gx, sizeof(float) * 4 * (size_t)taps, where);
    b->z = guard_alloc(&b->gz, sizeof(float) * (size_t)npad, where);
    b->qsum = guard_alloc(&b->gq, sizeof(int32_t) * (size_t)npad, where);
    assert_non_null(b->w);
    assert_non_null(b->x);
    assert_non_null(b->z);
    assert_non_null(b->qsum);
}

static void bufs_free(bufs_t *b)
{
    guard_free(&b->gw);
    guard_free(&b->gx);
    guard_free(&b->gz);
    guard_free(&b->gq);
}

static void fill_qsum(bufs_t *b, int taps, int npad)
{
    for (int n = 0; n < npad; n++) {
        int32_t s = 0;
        for (int t = 0; t < taps; t++)
            for (int i = 0; i < 4; i++)
                s += b->w[q_index(n, t, i, taps, npad)];
        b->qsum[n] = s;
    }
}

/* inputs of every kind the fixed point meets */
static float draw_x(uint32_t *s, int k)
{
    const float u = (float)lcg(s) / 16777216.0f;             /* [0, 1) */
    switch (lcg(s) % 10) {
    case 0: return (u - 0.5f) * 1e-6f;                       /* truncated low bits */
    case 1: return (u - 0.5f) * 40.0f;                       /* beyond the clamp */
    case 2: return lcg(s) % 2 ? ELM_X_LIMIT : -ELM_X_LIMIT;
    case 3: return k % 3 == 0 ? NAN : k % 3 == 1 ? INFINITY : -INFINITY;
    case 4: return (float)((int)(lcg(s) % 4096) - 2048) / 4096.0f;   /* X a multiple of 2^15 */
    case 5: return (float)((int)(lcg(s) % 64) - 32) / 8192.0f + 1.0f / 8192.0f; /* X = 2^14 mod 2^15 */
    default: return (u - 0.5f) * 6.0f;
    }
}

static void check_all_kernels(bufs_t *b, int taps, int npad, float step, int where, const char *what)
{
    static float want[MAX_NPAD];
    reference(b->w, b->x, taps, npad, step, want);
    for (int k = 0; k < K_ALL; k++) {
        if (!runnable(k))
            continue;
        memset(b->z, 0xff, sizeof(float) * (size_t)npad);
        run(k, b->w, b->qsum, b->x, taps, npad, step, b->z, where);
        for (int n = 0; n < npad; n++) {
            if (memcmp(&b->z[n], &want[n], sizeof want[n]) != 0)
                fail_msg("%s: kernel %d, taps %d, npad %d, unit %d: %a, want %a", what, k, taps, npad, n,
                         (double)b->z[n], (double)want[n]);
        }
    }
}

static void test_every_kernel_gives_the_definition(void **state)
{
    (void)state;
    static const int shapes[][2] = {{1, 16}, {2, 16}, {3, 32}, {4, 48}, {5, 64}, {6, 80}, {7, 96},
                                    {8, 112}, {9, 128}, {15, 144}, {16, 160}, {17, 176}, {1, 320},
                                    {33, 240}, {2, 304}, {MAX_TAPS - 1, 32}, {MAX_TAPS, 16},
                                    {MAX_TAPS, MAX_NPAD}};
    uint32_t s = 41;
    for (unsigned c = 0; c < sizeof shapes / sizeof shapes[0]; c++) {
        const int taps = shapes[c][0], npad = shapes[c][1];
        for (int where = GUARD_BEFORE; where <= GUARD_AFTER; where++) {
            bufs_t b;
            bufs_alloc(&b, taps, npad, where);
            for (long i = 0; i < (long)taps * npad * 4; i++)
                b.w[i] = (int8_t)(lcg(&s) & 0xffu);                     /* -128 .. 127 */
            for (int k = 0; k < 4 * taps; k++)
                b.x[k] = draw_x(&s, k);
            fill_qsum(&b, taps, npad);
            check_all_kernels(&b, taps, npad, ldexpf(1.0f, -(int)(lcg(&s) % 12)), where, "random");
            bufs_free(&b);
        }
    }
}

/* The extreme sums at the most taps: every weight the same extreme, every
 * input the same extreme (the clamp, or a low limb of -2^14), and zero inputs
 * (X = 0: its split is hi = 0, lo = 0, any other split of 0 has |lo| = 2^15). */
static void test_extreme_sums_stay_exact(void **state)
{
    (void)state;
    static const int8_t qs[] = {127, -127, -128};
    static const float xs[] = {ELM_X_LIMIT, -ELM_X_LIMIT, 0.0f, 1.0f / 8192.0f, -1.0f / 8192.0f,
                               3.0f / 8192.0f, 100.0f};
    const int taps = MAX_TAPS, npad = 32;
    bufs_t b;
    bufs_alloc(&b, taps, npad, GUARD_AFTER);
    for (unsigned a = 0; a < sizeof qs / sizeof qs[0]; a++)
        for (unsigned c = 0; c < sizeof xs / sizeof xs[0]; c++) {
            memset(b.w, (uint8_t)qs[a], (size_t)taps * (size_t)npad * 4);
            for (int k = 0; k < 4 * taps; k++)
                b.x[k] = xs[c];
            fill_qsum(&b, taps, npad);
            check_all_kernels(&b, taps, npad, 1.0f / 256.0f, GUARD_AFTER, "extreme");
        }
    bufs_free(&b);
}

/* float form: unit b 16 + j's weight of input k at w[(b fan_in + k) 16 + j],
 * its sum the products in input order (float), for 1 to 11 blocks (each
 * count of the 5-block register loop and its remainders). */
static void test_float_kernel_stays_in_bounds(void **state)
{
    (void)state;
    uint32_t s = 5;
    for (int taps = 1; taps <= 4; taps += 3) {
        const int fan_in = 4 * taps;
        for (int blocks = 1; blocks <= 11; blocks++) {
            const int npad = blocks * ELM_BLOCK;
            for (int where = GUARD_BEFORE; where <= GUARD_AFTER; where++) {
                guard_t gw, gx, gz;
                float *w = guard_alloc(&gw, sizeof(float) * (size_t)(npad * fan_in), where);
                float *x = guard_alloc(&gx, sizeof(float) * (size_t)fan_in, where);
                float *z = guard_alloc(&gz, sizeof(float) * (size_t)npad, where);
                assert_true(w && x && z);
                for (int i = 0; i < npad * fan_in; i++)
                    w[i] = (float)lcg(&s) / 8388608.0f - 1.0f;
                for (int k = 0; k < fan_in; k++)
                    x[k] = (float)lcg(&s) / 4194304.0f - 2.0f;
                elm_forward_float(w, x, taps, npad, z);
                for (int n = 0; n < npad; n++) {
                    float want = 0.0f;
                    for (int k = 0; k < fan_in; k++)
                        want += w[((n / ELM_BLOCK) * fan_in + k) * ELM_BLOCK + n % ELM_BLOCK] * x[k];
                    assert_memory_equal(&z[n], &want, sizeof want);
                }
                guard_free(&gw);
                guard_free(&gx);
                guard_free(&gz);
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_kernel_gives_the_definition),
        cmocka_unit_test(test_extreme_sums_stay_exact),
        cmocka_unit_test(test_float_kernel_stays_in_bounds),
    };
    return cmocka_run_group_tests_name("elm_forward_raw", tests, NULL, NULL);
}
