/*
 * fast_tanh.h - a cheaper tanhf for the hidden layer on the Cortex-M4F
 * (compile-time option HYQ_FAST_TANH, see fast_tanh_override.h and
 * docs/embedded.md).
 *
 *   tanh|x| = (1 - e) / (1 + e),  e = exp(-2|x|) = 2^t,  t = -2 log2(e) |x|
 *
 * t = n + f with n = floor(t) and f in [0, 1): 2^f is a degree-5 polynomial
 * (fitted here for minimum relative error on [0, 1): 7.5e-8, i.e. about float
 * rounding), 2^n goes straight into the exponent bits.  |x| is clamped to 9,
 * where float tanh is already 1 (1 - tanh 9 = 3e-8 < half an ulp of 1).
 * Below |x| = 2^-12 it returns x (exact to float there; it keeps tanh odd and
 * tanh 0 = 0).  One division, no table, no libm.
 * Max abs error over the real line 1.33e-7 (measured by test/c/test_fast_tanh.c,
 * which asserts the bound below; glibc's tanhf: 1.03e-7), odd, |result| <= 1,
 * monotone.
 */
#ifndef HYQ_FAST_TANH_H
#define HYQ_FAST_TANH_H

#include <stdint.h>
#include <string.h>

#define HYQ_FAST_TANH_CLAMP 9.0f
#define HYQ_FAST_TANH_MAX_ABS_ERR 2.0e-7f   /* bound asserted by the test */

static inline float hyq_fast_tanhf(float x)
{
    if (x != x)
        return x;                                   /* NaN stays NaN */
    float a = x < 0.0f ? -x : x;
    a = a < HYQ_FAST_TANH_CLAMP ? a : HYQ_FAST_TANH_CLAMP;
    const float t = a * -2.88539008f;               /* -2 log2(e) |x|, in [-26, 0] */
    int32_t n = (int32_t)t;                         /* truncates toward 0 ... */
    n -= (float)n > t ? 1 : 0;                      /* ... so step down to floor(t) */
    const float f = t - (float)n;                   /* [0, 1) */
    float p = 1.877576608e-03f;
    p = p * f + 8.989340252e-03f;
    p = p * f + 5.582631792e-02f;
    p = p * f + 2.401536171e-01f;
    p = p * f + 6.931530732e-01f;
    p = p * f + 9.999999251e-01f;                   /* 2^f */
    uint32_t bits;
    memcpy(&bits, &p, sizeof(bits));
    bits += (uint32_t)n << 23;                      /* * 2^n; n >= -26 keeps it normal */
    float e;
    memcpy(&e, &bits, sizeof(e));
    float r = (1.0f - e) / (1.0f + e);
    r = a < 2.44140625e-4f ? a : r;                 /* |x| < 2^-12: tanh x = x in float */
    return x < 0.0f ? -r : r;
}

#endif
