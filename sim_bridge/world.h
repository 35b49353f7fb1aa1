/*
 * world.h - the simulated world: its options (the one struct, used by the
 * simulator, the ode and vbus backends, ./hyq_sim and the tests), their
 * defaults, and the glue between the simulator and the firmware's types.
 */
#ifndef HYQ_WORLD_H
#define HYQ_WORLD_H

#include <stddef.h>
#include <stdint.h>

#include "hyq_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct world_options {
    const char *urdf_path;        /* robot model */
    uint64_t seed;                /* sensor noise and initial-state perturbation */
    double physics_dt;            /* s */
    int    substeps;              /* physics steps per control tick (HYQ_TICK_S / physics_dt) */
    double treadmill_speed;       /* belt speed [m/s], the belt moves toward -x; 0 = trotting in place */
    double grf_noise_std;         /* N, Gaussian, added to the measured GRF */
    double encoder_noise_std;     /* rad */
    double torque_bandwidth_hz;   /* first-order torque-loop lag; <= 0 = ideal torque source */
    int    velocity_limits;       /* 1: clamp joint speed at the URDF limit */
    double init_perturb;          /* rad, amplitude of the uniform perturbation of the standing pose */
    /* Valve-node watchdog, as on the robot's valve controllers: when no command
     * arrived (hyq_sim_set_torque) for more than this many ticks, the valves go to
     * damping only (-valve_safe_kd * qd) until the next command.  0 = off. */
    int    valve_watchdog_ticks;
    double valve_safe_kd;         /* N m s / rad */
    /* Sensor models of the realism factors (docs/realism.md); 0 = exact.
     * Each draws from its own stream of the seed, so switching one on leaves
     * the others' noise (and the load-cell noise) as it was. */
    double torque_noise_std;      /* N m, Gaussian, joint-torque sensors */
    double imu_att_noise_std;     /* rad, white, on roll/pitch/yaw */
    double imu_att_bias_std;      /* rad, a constant per axis drawn once per trial */
    double imu_rate_noise_std;    /* rad/s, white, on the angular velocity */
    double imu_rate_bias_std;     /* rad/s, constant per axis, drawn once */
    /* Not the world's but the bus's: the key file of --bus-auth (bus
     * backends; the ode backend refuses it).  NULL: the plain bus. */
    const char *bus_auth_keyfile;
} world_options_t;

/* The sensor models' magnitudes where a realism factor switches them on
 * (hyq_ctrl's defaults; docs/realism.md gives the sources). */
#define WORLD_TORQUE_NOISE_ON   1.0     /* N m: joint-torque sensors */
#define WORLD_IMU_ATT_NOISE_ON  0.002   /* rad: IMU attitude, white */
#define WORLD_IMU_ATT_BIAS_ON   0.0087  /* rad: IMU attitude bias, per trial */
#define WORLD_IMU_RATE_NOISE_ON 0.006   /* rad/s: gyro, white */
#define WORLD_IMU_RATE_BIAS_ON  0.0035  /* rad/s: gyro bias, per trial */

/* The bare simulator (test rigs): dt 0.001 s, one control tick per step call,
 * 40 Hz torque loop, velocity limits on, no noise, no perturbation, no
 * treadmill, seed 1, valve watchdog 20 ms; urdf_path NULL (the caller sets it). */
void world_options_rig(world_options_t *o);
/* The trial's world: the rig plus load-cell noise, the initial perturbation
 * and the repository's URDF (relative path). */
void world_options_default(world_options_t *o);

/* The simulator these options describe; NULL with a message in err. */
struct hyq_sim *world_create_sim(const world_options_t *w, char *err, size_t errlen);
/* What the robot's sensors report now, as the firmware reads it (float32,
 * every group fresh): the one conversion, for the ode backend and the bus nodes. */
void world_sense(const struct hyq_sim *sim, hyq_sensors_t *out);
/* A firmware command to the simulator's valves (held until the next one). */
void world_command(struct hyq_sim *sim, const hyq_command_t *cmd);

#ifdef __cplusplus
}
#endif
#endif
