/*
 * rls_x86.c - AVX-512 versions of the RLS update's passes 1 and 3 (rls.c),
 * for x86-64 hosts; compiled to nothing elsewhere.
 *
 * They do what the C in rls.c does, element for element and in the same
 * order, so they give the same bits (test/c/test_elm_kernels.c).  What they
 * add: the column tails are masked vector operations instead of scalar loops
 * (columns are 0..N-1 long, so tails are a large part), and pass 3 keeps b
 * in registers across the columns.
 */
#include "rls.h"

#include "simd.h"

#ifdef HYQ_HAVE_X86_KERNELS

#include <immintrin.h>

#define AVX512_TARGET __attribute__((target("avx512f,avx512bw,avx512dq,avx512vnni")))

_Static_assert(RLS_COL_PAD == 16, "the AVX-512 passes need columns padded to 16 floats");

static inline long col_start(int j)
{
    return rls_col_start(j);
}

static inline __attribute__((always_inline)) __mmask16 tail_mask(int rem)
{
    return (__mmask16)((1u << rem) - 1u);
}

/* f[j] = h[j] + dot(U(:, j), h): lanes i mod 16, then the halving tree. */
AVX512_TARGET static inline float column_dot(const float *col, const float *h, int j)
{
    __m512 acc = _mm512_setzero_ps();
    int i = 0;
    for (; i + 16 <= j; i += 16)
        acc = _mm512_add_ps(acc, _mm512_mul_ps(_mm512_load_ps(col + i), _mm512_loadu_ps(h + i)));
    if (i < j) {                                /* the padded tail: a whole vector, masked product */
        const __mmask16 m = tail_mask(j - i);
        acc = _mm512_mask_add_ps(acc, m, acc, _mm512_mul_ps(_mm512_load_ps(col + i), _mm512_maskz_loadu_ps(m, h + i)));
    }
    const __m256 s8 = _mm256_add_ps(_mm512_castps512_ps256(acc),
                                    _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(acc), 1)));
    const __m128 s4 = _mm_add_ps(_mm256_castps256_ps128(s8), _mm256_extractf128_ps(s8, 1));
    const __m128 s2 = _mm_add_ps(s4, _mm_movehl_ps(s4, s4));
    return _mm_cvtss_f32(_mm_add_ss(s2, _mm_shuffle_ps(s2, s2, 1)));
}

/* Sixteen columns j0 .. j0 + 15 (j0 a multiple of 16): they share their full
 * row chunks (j0 / 16 of them) and column j0 + c has a tail of c rows.  The
 * sixteen halving trees run side by side: each level adds the same lane
 * pairs as the per-column tree, two, four, eight, then sixteen columns per
 * vector (the classic transposing reduction). */
AVX512_TARGET static void sixteen_dots(const float *u, const float *h, int j0, float *f)
{
    __m512 a[16];
    const float *col[16];
    for (int c = 0; c < 16; c++) {
        a[c] = _mm512_setzero_ps();
        col[c] = u + col_start(j0 + c);
    }
    for (int i = 0; i < j0; i += 16) {
        const __m512 hv = _mm512_loadu_ps(h + i);
        for (int c = 0; c < 16; c++)
            a[c] = _mm512_add_ps(a[c], _mm512_mul_ps(_mm512_load_ps(col[c] + i), hv));
    }
    const __m512 ht = _mm512_loadu_ps(h + j0);
    for (int c = 1; c < 16; c++)
        a[c] = _mm512_mask_add_ps(a[c], tail_mask(c), a[c], _mm512_mul_ps(_mm512_load_ps(col[c] + j0), ht));
    __m512 b[8], q[4], d[2];
    for (int p = 0; p < 8; p++)         /* lane l + lane l + 8: columns 2p, 2p + 1 */
        b[p] = _mm512_add_ps(_mm512_shuffle_f32x4(a[2 * p], a[2 * p + 1], 0x44),
                             _mm512_shuffle_f32x4(a[2 * p], a[2 * p + 1], 0xee));
    for (int p = 0; p < 4; p++)         /* + 4: columns 4p .. 4p + 3, one per 128-bit quarter */
        q[p] = _mm512_add_ps(_mm512_shuffle_f32x4(b[2 * p], b[2 * p + 1], 0x88),
                             _mm512_shuffle_f32x4(b[2 * p], b[2 * p + 1], 0xdd));
    for (int p = 0; p < 2; p++)         /* + 2 */
        d[p] = _mm512_add_ps(_mm512_shuffle_ps(q[2 * p], q[2 * p + 1], _MM_SHUFFLE(1, 0, 1, 0)),
                             _mm512_shuffle_ps(q[2 * p], q[2 * p + 1], _MM_SHUFFLE(3, 2, 3, 2)));
    /* + 1: lane 4k + m holds column 4m + k */
    const __m512 e = _mm512_add_ps(_mm512_shuffle_ps(d[0], d[1], _MM_SHUFFLE(2, 0, 2, 0)),
                                   _mm512_shuffle_ps(d[0], d[1], _MM_SHUFFLE(3, 1, 3, 1)));
    const __m512i order = _mm512_setr_epi32(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
    _mm512_storeu_ps(f + j0, _mm512_add_ps(_mm512_loadu_ps(h + j0), _mm512_permutexvar_ps(order, e)));
}

AVX512_TARGET void rls_pass1_avx512(const float *u, const float *h, int n, float *f)
{
    int j = 0;
    for (; j + 16 <= n; j += 16)
        sixteen_dots(u, h, j, f);
    for (; j < n; j++)
        f[j] = h[j] + column_dot(u + col_start(j), h, j);
}

/* Pass 3 with b in registers: rows in groups of 5 chunks of 16 (80 rows),
 * one register of b per chunk; row i's b starts at v_i (its value once column
 * i is swept) and runs through the columns j > i in order, so each element
 * sees the operations of the column-at-a-time sweep in rls.c in the same
 * order, without b's store and reload per column, and the chunks give the
 * core five independent add chains. */
#define P3_ROWS 80                              /* 5 chunks of 16 rows */

/* Lanes of rows row0 .. j - 1 (k = j - row0 of them, clamped to 0 .. 16). */
static inline __attribute__((always_inline, target("bmi2"))) __mmask16 rows_below(int j, int row0)
{
    int k = j - row0;
    k = k < 0 ? 0 : k > 16 ? 16 : k;            /* BZHI reads only the index's low byte */
    return (__mmask16)_bzhi_u32(0xffffu, (unsigned)k);
}

/* One chunk's step for column j (only when the chunk has rows above j):
 * whole aligned vectors (the column's padding lanes are written back as 0),
 * so no load waits for a masked store to leave the core. */
#define P3_STEP(B, C)                                                                    \
    do {                                                                                 \
        const __mmask16 m = rows_below(j, g0 + 16 * (C));                                \
        const __m512 uo = _mm512_load_ps(col + 16 * (C));                                \
        _mm512_store_ps(col + 16 * (C), _mm512_maskz_add_ps(m, uo, _mm512_mul_ps(lj, B))); \
        B = _mm512_mask_add_ps(B, m, B, _mm512_mul_ps(vj, uo));                          \
    } while (0)

__attribute__((target("avx512f,avx512bw,avx512dq,avx512vnni,bmi2")))
void rls_pass3_avx512(float *u, float *b, const float *lam, const float *v, int n)
{
    for (int g0 = 0; g0 < n; g0 += P3_ROWS) {
        __m512 b0 = _mm512_maskz_loadu_ps(rows_below(n, g0), v + g0);
        __m512 b1 = _mm512_maskz_loadu_ps(rows_below(n, g0 + 16), v + g0 + 16);
        __m512 b2 = _mm512_maskz_loadu_ps(rows_below(n, g0 + 32), v + g0 + 32);
        __m512 b3 = _mm512_maskz_loadu_ps(rows_below(n, g0 + 48), v + g0 + 48);
        __m512 b4 = _mm512_maskz_loadu_ps(rows_below(n, g0 + 64), v + g0 + 64);
        for (int j = g0 + 1; j < n; j++) {
            const __m512 lj = _mm512_set1_ps(lam[j]), vj = _mm512_set1_ps(v[j]);
            float *col = u + col_start(j) + g0;
            P3_STEP(b0, 0);
            if (j > g0 + 16)
                P3_STEP(b1, 1);
            if (j > g0 + 32)
                P3_STEP(b2, 2);
            if (j > g0 + 48)
                P3_STEP(b3, 3);
            if (j > g0 + 64)
                P3_STEP(b4, 4);
        }
        _mm512_mask_storeu_ps(b + g0, rows_below(n, g0), b0);
        _mm512_mask_storeu_ps(b + g0 + 16, rows_below(n, g0 + 16), b1);
        _mm512_mask_storeu_ps(b + g0 + 32, rows_below(n, g0 + 32), b2);
        _mm512_mask_storeu_ps(b + g0 + 48, rows_below(n, g0 + 48), b3);
        _mm512_mask_storeu_ps(b + g0 + 64, rows_below(n, g0 + 64), b4);
    }
}

#endif
