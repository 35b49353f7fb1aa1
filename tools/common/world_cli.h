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
      "seed of the trial: sensor noise, start, world spread", NULL, "seed", 1, NULL }
#define WORLD_OPT_SPEED(W)                                                                                 \
    { "speed", CLI_DOUBLE, &(W)->treadmill_speed, 0.0, 1.0, NULL,                                          \
      "treadmill speed [m/s] (the controller trots forward at it), 0 = in place", NULL, "speed_m_s", 1, NULL }
#define WORLD_OPT_GRF_NOISE(W)                                                                             \
    { "grf-noise", CLI_DOUBLE, &(W)->grf_noise_std, 0.0, 1000.0, NULL, "load-cell noise std [N]", NULL,    \
      "grf_noise_n", 0, NULL }
#define WORLD_OPT_PHYSICS_DT(W)                                                                            \
    { "physics-dt", CLI_DOUBLE, &(W)->physics_dt, 1e-4, HYQ_TICK_S, NULL,                                 \
      "physics step [s], must divide the control tick", NULL, "physics_dt", 1, NULL }
/* The index is world_options_t.spread: off 0, on 1. */
#define WORLD_OPT_SPREAD(W)                                                                                \
    { "world-spread", CLI_CHOICE, &(W)->spread, 0, 0, "off|on",                                            \
      "draw the ground (friction, contact stiffness and damping), the load-cell noise and the start from "  \
      "--seed (docs/experiment.md); off: the nominal world", NULL, "world_spread", 0, NULL }
#define WORLD_OPT_QUICKSTEP_ITERS(W)                                                                       \
    { "quickstep-iters", CLI_UINT, &(W)->quickstep_iters, 1, 100, NULL,                                    \
      "QuickStep solver iterations per physics step", NULL, "quickstep_iters", 1, NULL }
/* The index is world_options_t.solver: WORLD_SOLVER_QUICKSTEP 0, WORLD_SOLVER_EXACT 1. */
#define WORLD_OPT_SOLVER(W)                                                                                \
    { "solver", CLI_CHOICE, &(W)->solver, 0, 0, "quickstep|exact",                                         \
      "physics solver: QuickStep (iterative, --quickstep-iters) or exact (ODE's dWorldStep, ~3x slower)",    \
      NULL, "solver", 1, NULL }
#define WORLD_OPT_URDF(W)                                                                                  \
    { "urdf", CLI_STRING, &(W)->urdf_path, 0, 0, NULL, "robot model", NULL, NULL, 0,                       \
      "sim_bridge/model/hyq.urdf next to the program" }

/* The sensor models of the realism factors (docs/realism.md).  The joint-torque
 * sensors' noise goes to the world; the IMU's four magnitudes go to DBL, the
 * program's own, since they reach the world only with --trunk-state=estimate. */
#define WORLD_OPT_TORQUE_NOISE(W)                                                                          \
    { "torque-noise", CLI_DOUBLE, &(W)->torque_noise_std, 0.0, 100.0, NULL,                               \
      "joint-torque sensor noise std [N m]", NULL, "torque_noise_nm", 0, NULL }
#define WORLD_OPT_IMU_NOISE(DBL)                                                                           \
    { "imu-noise", CLI_DOUBLE, (DBL), 0.0, 1.0, NULL, "with --trunk-state=estimate: attitude noise std [rad]", \
      NULL, "imu_noise_rad", 0, NULL }
#define WORLD_OPT_IMU_BIAS(DBL)                                                                            \
    { "imu-bias", CLI_DOUBLE, (DBL), 0.0, 1.0, NULL,                                                       \
      "with --trunk-state=estimate: attitude bias std, drawn per trial [rad]", NULL, "imu_bias_rad", 0, NULL }
#define WORLD_OPT_GYRO_NOISE(DBL)                                                                          \
    { "gyro-noise", CLI_DOUBLE, (DBL), 0.0, 10.0, NULL, "with --trunk-state=estimate: rate noise std [rad/s]", \
      NULL, "gyro_noise_rad_s", 0, NULL }
#define WORLD_OPT_GYRO_BIAS(DBL)                                                                           \
    { "gyro-bias", CLI_DOUBLE, (DBL), 0.0, 10.0, NULL,                                                     \
      "with --trunk-state=estimate: rate bias std, drawn per trial [rad/s]", NULL, "gyro_bias_rad_s", 0, NULL }

/* After parsing: the physics steps per control tick and the world's spread,
 * drawn from --seed (world_options_draw_spread).  0, or -1 with a one-line
 * message (--physics-dt does not divide the tick). */
int world_cli_finish(world_options_t *w, char *err, size_t errlen);

#endif
