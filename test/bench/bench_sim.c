/*
 * bench_sim.c - simulator speed: 180 s of PD standing at the default
 * configuration (WORLD_PHYSICS_DT, a control tick of substeps, QuickStep), plus 20 s with the exact
 * dWorldStep solver for comparison.  Writes one JSON object to argv[2].
 * Usage: bench_sim URDF OUT.json
 */
#include <stdio.h>
#include <time.h>

#include "hyq_sim.h"

#define KP 350.0
#define KD 15.0

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Wall seconds for `seconds` of simulated PD standing; -1 on error. */
static double run(const char *urdf, double seconds, int exact, double *physics_steps)
{
    world_options_t c;
    world_options_rig(&c);
    c.urdf_path = urdf;
    char err[256];
    hyq_sim_t *s = hyq_sim_create(&c, err, sizeof err);
    if (!s) { fprintf(stderr, "bench_sim: %s\n", err); return -1.0; }
    hyq_sim_set_solver(s, exact, 0);
    double q0[HYQ_SIM_JOINTS], tau[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    hyq_sim_state_t st;
    hyq_sim_read(s, &st);
    const long ticks = (long)(seconds / (c.physics_dt * c.substeps) + 0.5);
    const double t0 = now_s();
    for (long k = 0; k < ticks; ++k) {
        for (int j = 0; j < HYQ_SIM_JOINTS; ++j) tau[j] = KP * (q0[j] - st.q[j]) - KD * st.qd[j];
        hyq_sim_set_torque(s, tau);
        hyq_sim_step_tick(s);
        hyq_sim_read(s, &st);
    }
    const double wall = now_s() - t0;
    *physics_steps = (double)ticks * c.substeps;
    if (!(st.trunk_pos[2] > 0.4)) fprintf(stderr, "bench_sim: warning: robot fell (z %.3f)\n", st.trunk_pos[2]);
    hyq_sim_destroy(s);
    return wall;
}

int main(int argc, char **argv)
{
    if (argc != 3) { fprintf(stderr, "usage: bench_sim URDF OUT.json\n"); return 2; }
    const double sim_s = 180.0, exact_s = 20.0;
    double steps, steps_exact;
    const double wall = run(argv[1], sim_s, 0, &steps);
    const double wall_exact = run(argv[1], exact_s, 1, &steps_exact);
    if (wall < 0.0 || wall_exact < 0.0) return 1;
    FILE *f = fopen(argv[2], "w");
    if (!f) { perror(argv[2]); return 1; }
    fprintf(f, "{\"sim_us_per_physics_step\": %.3f, \"sim_realtime_factor_standing\": %.1f, "
               "\"sim_wall_s_180s_standing\": %.3f, \"sim_us_per_physics_step_exact_solver\": %.3f}\n",
            1e6 * wall / steps, sim_s / wall, wall, 1e6 * wall_exact / steps_exact);
    fclose(f);
    return 0;
}
