/*
 * world_cli.h - the simulated world's command-line options, written once for
 * both programs that build a world (hyq_ctrl, hyq_sim): one cli_option_t row
 * each, filled into a world_options_t (sim_bridge/world.h).  W is a
 * world_options_t *; its values before parsing are the defaults --help shows.
 */
#ifndef HYQ_WORLD_CLI_H
#define HYQ_WORLD_CLI_H

#include <stddef.h>

#include "cli.h"
#include "hyq_timing.h"
#include "world.h"

#define WORLD_OPT_SEED(W)                                                                                  \
    { "seed", CLI_UINT, &(W)->seed, 0, 9007199254740991.0, NULL,                                           \
      "seed of the sensor noise and initial perturbation", NULL, "seed", 1, NULL }
#define WORLD_OPT_SPEED(W)                                                                                 \
    { "speed", CLI_DOUBLE, &(W)->treadmill_speed, 0.0, 1.0, NULL,                                          \
      "treadmill speed [m/s] (the controller trots forward at it), 0 = in place", NULL, "speed_m_s", 1, NULL }
#define WORLD_OPT_GRF_NOISE(W)                                                                             \
    { "grf-noise", CLI_DOUBLE, &(W)->grf_noise_std, 0.0, 1000.0, NULL, "load-cell noise std [N]", NULL,    \
      "grf_noise_n", 0, NULL }
#define WORLD_OPT_PHYSICS_DT(W)                                                                            \
    { "physics-dt", CLI_DOUBLE, &(W)->physics_dt, 1e-4, HYQ_TICK_S, NULL,                                 \
      "physics step [s], must divide the control tick", NULL, "physics_dt", 0, NULL }
#define WORLD_OPT_URDF(W)                                                                                  \
    { "urdf", CLI_STRING, &(W)->urdf_path, 0, 0, NULL, "robot model", NULL, NULL, 0,                       \
      "sim_bridge/model/hyq.urdf next to the program" }

/* After parsing: the physics steps per control tick.  0, or -1 with a
 * one-line message (--physics-dt does not divide the tick). */
int world_cli_finish(world_options_t *w, char *err, size_t errlen);

#endif
