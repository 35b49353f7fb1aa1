/*
 * rng.h - the project's small seeded pseudo-random generators; callers own the
 * state, there is no global generator.
 *
 *   PCG32 (XSH-RR output): draws the ELM's fixed input weights reproducibly
 *   from one 32-bit seed; anyone needing reproducible noise in the firmware
 *   may reuse it.
 *   splitmix64: one 64-bit word of state; the host's fault injectors draw
 *   from it (hal/hal_fault.c, hal/can/can_frame_faults.c) and the simulator
 *   seeds its xoshiro256** with it (sim_bridge/sim_rng.hpp).  Header-only.
 */
#ifndef HYQ_RNG_H
#define HYQ_RNG_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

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

/* splitmix64 (Steele, Lea, Flood 2014): advances *state, returns 64 bits. */
static inline uint64_t rng_splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
/* Uniform double in [0, 1) from the top 53 bits of the next splitmix64 word (host side). */
static inline double rng_splitmix64_uniform(uint64_t *state)
{
    return (double)(rng_splitmix64(state) >> 11) * (1.0 / 9007199254740992.0);
}

#ifdef __cplusplus
}
#endif

#endif
