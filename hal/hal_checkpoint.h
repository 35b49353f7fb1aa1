/*
 * hal_checkpoint.h - what the simulator-backed backends (ode, vbus) share to
 * implement checkpoint_save / checkpoint_restore (hal.h): the simulator's
 * section followed by one section of the backend's own state (kind HALB,
 * identified by the backend's name), listed by its visit function.
 */
#ifndef HYQ_HAL_CHECKPOINT_H
#define HYQ_HAL_CHECKPOINT_H

#include "checkpoint.h"
#include "hal.h"
#include "hyq_sim.h"

/* The bytes (buf NULL: their number) or -errno with h->error. */
long hal_sim_checkpoint_save(hal_t *h, const hyq_sim_t *sim, ckpt_visit_t visit, void *state, uint8_t *buf,
                             size_t len);
/* Reads the backend's section into `state` (a copy the caller applies on 0)
 * and restores sim: 0, or -EINVAL with h->error and neither touched. */
int hal_sim_checkpoint_restore(hal_t *h, hyq_sim_t *sim, ckpt_visit_t visit, void *state, const uint8_t *buf,
                               size_t len);

#endif
