/*
 * rng.h - a small seeded pseudo-random generator (PCG32, XSH-RR output).
 *
 * Used to draw the ELM's fixed input weights reproducibly from one 32-bit
 * seed; anyone needing reproducible noise in the firmware may reuse it.
 * The state is a caller-owned struct; there is no global generator.
 */
#ifndef HYQ_RNG_H
#define HYQ_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t state;
    uint64_t inc;   /* stream selector, always odd */
} rng_t;

/* Seed the generator; the same seed always gives the same sequence. */
void rng_seed(rng_t *r, uint32_t seed);
/* Next 32 uniformly distributed bits. */
uint32_t rng_next_u32(rng_t *r);
/* Uniform float in [lo, hi) built from the top 24 bits (exact in float32). */
float rng_uniform(rng_t *r, float lo, float hi);

#endif
