/* trial.c - builds and closes one run of hyq_ctrl (see trial.h). */
#include "trial.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bus_stats.h"
#include "hal_fault.h"
#include "hyq_timing.h"
#include "json_out.h"
#include "program.h"
#include "trial_checkpoint.h"

int trial_mkdir_p(const char *path)
{
    char tmp[PATH_MAX];
    snprintf(tmp, sizeof(tmp), "%s", path);
    for (char *p = tmp + 1; *p; p++) {
        if (*p == '/') {
            *p = '\0';
            if (mkdir(tmp, 0777) != 0 && errno != EEXIST)
                return -1;
            *p = '/';
        }
    }
    return (mkdir(tmp, 0777) != 0 && errno != EEXIST) ? -1 : 0;
}

static int bad(const char *what, const char *why)
{
    fprintf(stderr, "hyq_ctrl: %s%s%s\n", what, *why ? ": " : "", why);
    return 2;
}

/* The realism factors need sensors a backend may not have (hal_ops_t.caps):
 * 0, or -1 with a message naming the option and the backends that have them. */
static int check_backend_caps(const hal_t *h, const hyq_ctrl_config_t *c, char *err, size_t errlen)
{
    char with[128];
    if (c->grf_source == CTRL_GRF_JOINT_TORQUES && !hal_supports(h, HAL_OP_JOINT_TORQUE)) {
        hal_backends_with(HAL_OP_JOINT_TORQUE, with, sizeof(with));
        snprintf(err, errlen, "--grf-source=torques needs joint-torque sensors, which --hal=%s does not provide "
                 "(the DBC has no frame for them): use %s", hal_name(h), with);
        return -1;
    }
    if (c->trunk_state == CTRL_TRUNK_STATE_LEG_ODOMETRY && !hal_supports(h, HAL_OP_IMU_MODEL)) {
        hal_backends_with(HAL_OP_IMU_MODEL, with, sizeof(with));
        snprintf(err, errlen, "--trunk-state=estimate needs the simulated IMU model, which --hal=%s does not carry: "
                 "use %s", hal_name(h), with);
        return -1;
    }
    return 0;
}

uint64_t trial_total_ticks(const ctrl_options_t *o)
{
    return (uint64_t)llround(o->duration_s * HYQ_TICK_HZ);
}

/* The backend, and the fault decorator around it when --fault was given. */
static int open_hal(trial_t *t, const ctrl_options_t *o)
{
    const world_options_t world = ctrl_options_world(o);
    const uint64_t end = trial_total_ticks(o);
    const hal_config_t cfg = {
        .world = &world, .seed = o->world.seed, .bus_auth_keyfile = o->bus_auth_keyfile, .bus_report = bus_stats_report,
        .end_tick = end <= UINT32_MAX ? (uint32_t)end : 0u,
    };
    if (hal_open(&t->hal, o->hal_spec, &cfg) != 0) {
        char spec[200]; /* bad input is one line, whatever it contained (found by test_faults_bus.py) */
        snprintf(spec, sizeof(spec), "--hal=%s", o->hal_spec);
        return bad(program_one_line(spec), program_one_line(t->hal.error));
    }
    char err[512];
    if (check_backend_caps(&t->hal, &o->cfg, err, sizeof(err)) != 0) {
        hal_close(&t->hal);
        return bad(err, "");
    }
    if (o->n_faults > 0) {
        hal_t inner = t->hal;
        if (hal_fault_wrap(&t->hal, &inner, o->faults, o->n_faults, o->world.seed, HYQ_TICK_S) != 0) {
            hal_close(&inner);
            return bad(t->hal.error, "");
        }
    }
    return 0;
}

/* --rerun=ADDR: the trial log's events, as they are written, to a Python
 * sidecar that forwards them to the Rerun viewer at ADDR (rerun_sidecar.h). */
static int open_rerun(trial_t *t, const char *addr)
{
    char python[PATH_MAX], connect[PATH_MAX], err[512];
    program_path(python, sizeof(python), ".venv/bin/python");
    snprintf(connect, sizeof(connect), "--connect=%s", addr);
    char *const argv[] = { python, "-m", "hyqtools.hyq_rerun", connect, "-", NULL };
    if (!(t->rerun = rerun_sidecar_start(argv, err, sizeof(err)))) {
        if (err[0]) /* else the sidecar said why, in one line */
            fprintf(stderr, "hyq_ctrl: --rerun: %s\n", err);
        return 2;
    }
    trial_log_json(rerun_sidecar_log(t->rerun), "HYQ_TRIAL", 0, t->json);
    return 0;
}

/* The trial log, opened with the options record (HYQ_TRIAL), and the same
 * events live on LCM with --lcm-url. */
static int open_outputs(trial_t *t, const ctrl_options_t *o)
{
    char err[512], path[PATH_MAX + 32];
    if (trial_mkdir_p(o->out_dir) != 0) {
        snprintf(err, sizeof(err), "cannot create %s: %s", o->out_dir, strerror(errno));
        return bad("--out", err);
    }
    /* A summary.json left by an earlier trial in this --out would stand beside
     * this trial's log as if it were its result, should this one not finish. */
    snprintf(path, sizeof(path), "%s/summary.json", o->out_dir);
    if (unlink(path) != 0 && errno != ENOENT) {
        snprintf(err, sizeof(err), "cannot remove the earlier summary.json: %s", strerror(errno));
        return bad("--out", err);
    }
    snprintf(path, sizeof(path), "%s/trial.lcmlog", o->out_dir);
    if (!(t->log = trial_log_open(o->no_log ? NULL : path, err, sizeof(err))))
        return bad("--out", err);
    json_out_t j;
    json_init(&j, t->json, sizeof(t->json));
    json_begin_object(&j, NULL);
    ctrl_options_json(&j, o, CLI_ECHO_RECORD);
    /* what trunk_pos/trunk_rpy of the ticks are (the viewers label the pose with it) */
    double gt_pos[3], gt_rpy[3];
    json_string(&j, "trunk_pose", hal_ground_truth(&t->hal, gt_pos, gt_rpy) == 0 ? "ground_truth" : "estimate");
    json_end_object(&j);
    trial_log_json(t->log, "HYQ_TRIAL", 0, t->json);
    t->log_start = trial_log_position(t->log);
    if (o->lcm_url) {
        if (!(t->tele = lcm_telemetry_open(o->lcm_url, err, sizeof(err))))
            return bad("--lcm-url", err);
        lcm_telemetry_json(t->tele, "HYQ_TRIAL", 0, t->json);
        if (!o->realtime && lcm_telemetry_may_drop(o->lcm_url))
            fprintf(stderr, "hyq_ctrl: --lcm-url without --realtime publishes as fast as the simulation runs (thousands "
                            "of messages/s): live receivers such as lcm-logger and lcm-spy may drop some; add "
                            "--realtime for a %d Hz stream\n", (int)HYQ_TICK_HZ);
    }
    if (o->rerun_addr && open_rerun(t, o->rerun_addr) != 0)
        return 2;
    return 0;
}

int trial_open(trial_t *t, const ctrl_options_t *o, const trial_resume_t *resume)
{
    memset(t, 0, sizeof(*t));
    t->opt = o;
    /* resumed: the controller of the checkpoint's configuration, restored below */
    const int rc = hyq_ctrl_init(&t->ctrl, resume ? trial_resume_config(resume) : &o->cfg);
    if (rc != 0)
        return bad("inconsistent controller configuration", strerror(-rc));
    if (open_hal(t, o) != 0)
        return 2;
    if (open_outputs(t, o) != 0 || (resume && trial_resume_state(t, resume) != 0)) {
        trial_close(t);
        return 2;
    }
    return 0;
}

void trial_close(trial_t *t)
{
    if (t->log)
        trial_log_close(t->log);
    if (t->tele)
        lcm_telemetry_close(t->tele);
    if (t->rerun) {
        const int st = rerun_sidecar_finish(t->rerun);
        if (st != 0)
            fprintf(stderr, "hyq_ctrl: --rerun: the viewer sidecar exited with status %d\n", st);
    }
    if (t->hal.ops)
        hal_close(&t->hal);
    t->log = NULL;
    t->tele = NULL;
    t->rerun = NULL;
}
