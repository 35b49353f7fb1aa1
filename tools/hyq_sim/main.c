/*
 * hyq_sim - the ODE-simulated HyQ behind a CAN bus: the hardware-in-the-loop
 * shim.  The valve nodes take torque frames, the encoders, load cells and IMU
 * answer each SYNC frame (protocol: hal/can/hyq.dbc, docs/can_protocol.md).
 *
 *   ./hyq_sim --bus=can:vcan0 [world options as hyq_ctrl's] [--realtime]
 *   ./hyq_ctrl --hal=can:vcan0 ...          (in another process)
 *
 * Lock-step by default: physics advances one control tick per SYNC, as fast
 * as the controller runs.  --realtime answers SYNC(k) no earlier than
 * t0 + k ticks (HYQ_TICK_S) of the wall clock and reports the achieved rate and jitter.
 * --fault=KIND:ARGS (repeatable): faults on the simulator's side of the bus,
 * on its outgoing frames (sensors, heartbeats; hal/can/can_frame_faults.h):
 * corrupt:PROB, drop:PROB, dup:PROB, and kill-sim:AT (the process stops
 * answering at simulated time AT and exits 4, as if it had died).
 * Exits 0 after the controller's SHUTDOWN, 3 when the controller goes silent
 * (--idle-timeout), 4 after kill-sim, 2 on bad input (one line) or a missing
 * interface.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "can/can_frame_faults.h"
#include "bus/can_sim_nodes.h"
#include "can/can_transport.h"
#include "cli.h"
#include "program.h"
#include "world_cli.h"
#include "hal.h"
#include "world.h"
#include "hal_fault.h"
#include "hyq_sim.h"
#include "hyq_timing.h"

static volatile sig_atomic_t g_stop; /* set by the signal handler only */
static void on_signal(int sig) { g_stop = sig; }

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void sleep_until(double t)
{
    struct timespec ts = { (time_t)t, (long)((t - floor(t)) * 1e9) };
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR && !g_stop) {
    }
}

/* Period statistics of the answers in --realtime mode (Welford). */
typedef struct {
    double last, n, mean, m2, max_dev, t_first;
    long overruns; /* answers later than their deadline by more than a tick */
} rate_stats_t;

static void rate_add(rate_stats_t *r, double t, double period)
{
    if (r->last > 0.0) {
        const double p = t - r->last;
        r->n += 1.0;
        const double d = p - r->mean;
        r->mean += d / r->n;
        r->m2 += d * (p - r->mean);
        if (fabs(p - period) > r->max_dev)
            r->max_dev = fabs(p - period);
    } else {
        r->t_first = t;
    }
    r->last = t;
}

/* Sends n frames, each through the fault injector (ff NULL: none). */
static int send_all(can_transport_t *t, const hyq_can_frame_t *fr, int n, double timeout_s, can_ff_t *ff)
{
    hyq_can_frame_t f[2 * CAN_SIM_MAX_REPLY];
    int m = 0;
    for (int i = 0; i < n; i++) {
        hyq_can_frame_t g = fr[i];
        const int copies = ff ? can_ff_filter(ff, &g) : 1;
        for (int c = 0; c < copies; c++)
            f[m++] = g;
    }
    n = m;
    for (int i = 0; i < n; i++) {
        const double end = mono_s() + timeout_s;
        int rc;
        while ((rc = can_send(t, &f[i])) == -EAGAIN && mono_s() < end) {
            struct timespec nap = { 0, 100000 };
            nanosleep(&nap, NULL);
        }
        if (rc != 0)
            return rc;
    }
    return 0;
}

int main(int argc, char **argv)
{
    world_options_t world;
    world_options_default(&world);
    static char urdf_buf[4200];
    program_path(urdf_buf, sizeof(urdf_buf), "sim_bridge/model/hyq.urdf");
    world.urdf_path = urdf_buf;
    const char *bus = NULL, *stats_path = NULL;
    double idle_timeout = 5.0, start_timeout = 60.0;
    int realtime = 0, quiet = 0;
    uint64_t spin_us = 0;
    cli_list_t fault_args = { { 0 }, 0 };
    const cli_option_t opts[] = {
        { "bus", CLI_STRING, &bus, 0, 0, NULL, "can:IFACE, e.g. can:vcan0 (required)", NULL, NULL, 0, NULL },
        { "realtime", CLI_FLAG, &realtime, 0, 0, NULL,
          "pace the answers at the control rate of the wall clock; report rate and jitter", NULL, NULL, 0, NULL },
        WORLD_OPT_SEED(&world),
        WORLD_OPT_SPEED(&world),
        WORLD_OPT_GRF_NOISE(&world),
        WORLD_OPT_PHYSICS_DT(&world),
        WORLD_OPT_URDF(&world),
        { "idle-timeout", CLI_DOUBLE, &idle_timeout, 0.01, 3600.0, NULL,
          "exit 3 when the controller is silent this long [s]", NULL, NULL, 0, NULL },
        { "start-timeout", CLI_DOUBLE, &start_timeout, 0.01, 3600.0, NULL,
          "exit 3 when no controller appears within [s]", NULL, NULL, 0, NULL },
        { "spin", CLI_UINT, &spin_us, 0, 1e6, NULL, "busy-poll this long [us] before sleeping on the socket", NULL,
          NULL, 0, NULL },
        { "stats", CLI_STRING, &stats_path, 0, 0, NULL, "write the bus and timing statistics as JSON here", NULL,
          NULL, 0, "none" },
        { "quiet", CLI_FLAG, &quiet, 0, 0, NULL, "no report on stderr", NULL, NULL, 0, NULL },
        { "fault", CLI_LIST, &fault_args, 0, 0, NULL,
          "corrupt:PROB, drop:PROB, dup:PROB (outgoing frames) or kill-sim:AT, repeatable", NULL, NULL, 0, NULL },
    };
    const size_t nopts = sizeof(opts) / sizeof(opts[0]);
    char err[512];
    int rc = cli_parse(argc, argv, opts, nopts, err, sizeof(err));
    if (rc == 1) {
        cli_usage(stdout, "hyq_sim", "The ODE-simulated HyQ behind a CAN bus (valves, encoders, load cells, IMU).", opts, nopts);
        return 0;
    }
    if (rc < 0) {
        fprintf(stderr, "hyq_sim: %s\n", err);
        return 2;
    }
    if (!bus || strncmp(bus, "can:", 4) != 0 || !bus[4]) {
        fprintf(stderr, "hyq_sim: --bus=can:IFACE is required (e.g. --bus=can:vcan0)\n");
        return 2;
    }
    if (world_cli_finish(&world, err, sizeof(err)) != 0) {
        fprintf(stderr, "hyq_sim: %s\n", err);
        return 2;
    }
    /* the same injector as the controller's bus backends, on this side's frames */
    can_ff_t ff;
    can_ff_init(&ff, world.seed ^ 0x73696dull); /* "sim": a stream apart from the controller's */
    for (int i = 0; i < fault_args.n; i++) {
        hal_fault_spec_t fs;
        if (hal_fault_parse(fault_args.items[i], &fs, err, sizeof(err)) != 0) {
            fprintf(stderr, "hyq_sim: %s\n", err);
            return 2;
        }
        if (fs.kind == HAL_FAULT_BUSOFF || can_ff_add(&ff, &fs, HYQ_TICK_S) != 0) {
            fprintf(stderr, "hyq_sim: --fault=%.60s: not a simulator-side fault (corrupt, drop, dup, kill-sim; "
                            "the others go to hyq_ctrl)\n", fault_args.items[i]);
            return 2;
        }
    }

    /* the world first: a bad --urdf is bad input, whatever the bus */
    static can_sim_nodes_t nodes; /* the simulator handle and the E2E state */
    if (can_sim_nodes_init(&nodes, &world, err, sizeof(err)) != 0) {
        fprintf(stderr, "hyq_sim: --urdf=%s: %s\n", world.urdf_path, program_one_line(err)); /* whatever the model loader said */
        return 2;
    }
    can_transport_t tr;
    rc = can_socketcan_open(&tr, bus + 4, err, sizeof(err));
    if (rc != 0) {
        fprintf(stderr, "hyq_sim: --bus=%s: %s\n", bus, err);
        can_sim_nodes_free(&nodes);
        return 2;
    }
    tr.spin_us = (int)spin_us;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    if (!quiet)
        fprintf(stderr, "hyq_sim: on %s%s, waiting for the controller\n", bus + 4, realtime ? " (realtime)" : "");

    const double period = HYQ_TICK_S;
    double t0 = -1.0, last_rx = mono_s();
    uint32_t tick0 = 0;
    rate_stats_t rs = { 0 };
    int exit_code = 0, seen_any = 0;
    const double t_start = mono_s();
    while (!g_stop && !nodes.shutdown) {
        hyq_can_frame_t f, out[CAN_SIM_MAX_REPLY];
        uint64_t ts;
        int r = can_recv(&tr, &f, &ts);
        if (r < 0) {
            fprintf(stderr, "hyq_sim: receive: %s\n", strerror(-r));
            exit_code = 1;
            break;
        }
        if (r == 0) {
            const double limit = seen_any ? idle_timeout : start_timeout;
            if (mono_s() - last_rx > limit) {
                fprintf(stderr, "hyq_sim: no frame from the controller for %.1f s: stopping [controller lost]\n", limit);
                exit_code = 3;
                break;
            }
            can_wait(&tr, 100);
            continue;
        }
        last_rx = mono_s();
        seen_any = 1;
        const int n = can_sim_nodes_on_frame(&nodes, &f, out);
        if (nodes.last_was_sync && nodes.tick > 0 && can_ff_sim_dead(&ff, nodes.tick)) {
            fprintf(stderr, "hyq_sim: --fault=kill-sim: dead at tick %u, answering nothing more\n", nodes.tick);
            exit_code = 4;
            break;
        }
        if (realtime && nodes.last_was_sync) {
            if (t0 < 0.0) {
                t0 = mono_s();
                tick0 = nodes.tick;
            }
            const double deadline = t0 + (double)(nodes.tick - tick0) * period;
            const double now = mono_s();
            if (now < deadline)
                sleep_until(deadline);
            else if (now > deadline + period)
                rs.overruns++;
            rate_add(&rs, mono_s(), period);
        }
        if (n > 0 && (rc = send_all(&tr, out, n, 1.0, nodes.tick > 0 ? &ff : NULL)) != 0) {
            fprintf(stderr, "hyq_sim: send: %s\n", strerror(-rc));
            exit_code = 1;
            break;
        }
    }
    const hyq_can_rx_stats_t *s = &nodes.ep.stats;
    hyq_sim_state_t sim_state;
    hyq_sim_read(nodes.sim, &sim_state);
    const double wall = mono_s() - t_start;
    const double rate = rs.n > 0 ? 1.0 / rs.mean : 0.0;
    const double jitter = rs.n > 1 ? sqrt(rs.m2 / (rs.n - 1.0)) : 0.0;
    char line[1600];
    snprintf(line, sizeof(line),
             "{\"bus\": \"%s\", \"ticks\": %u, \"syncs\": %llu, \"tick_jumps\": %llu, \"missed_commands\": %llu, "
             "\"accepted\": %u, \"rejected\": %u, \"unknown_id\": %u, \"bad_length\": %u, \"bad_crc\": %u, "
             "\"repeated\": %u, \"wrong_sequence\": %u, \"lost\": %u, \"tx_frames\": %llu, \"rx_frames\": %llu, "
             "\"rx_overflow\": %llu, \"bus_state\": \"%s\", \"wall_s\": %.3f, \"realtime\": %s, "
             "\"valve_timeouts\": %u, \"ticks_caught_up\": %llu, \"counter_errors\": %u, "
             "\"injected\": {\"corrupted\": %llu, \"dropped\": %llu, \"duplicated\": %llu}, "
             "\"rate_hz\": %.3f, \"period_jitter_ms\": %.4f, \"period_max_dev_ms\": %.4f, \"overruns\": %ld, "
             "\"exit\": %d}",
             bus, nodes.tick, (unsigned long long)nodes.syncs, (unsigned long long)nodes.tick_jumps,
             (unsigned long long)nodes.missed_commands, s->accepted, hyq_can_rejected(s), s->unknown_id,
             s->bad_length, s->bad_crc, s->repeated, s->wrong_sequence, s->lost,
             (unsigned long long)tr.health.tx_frames, (unsigned long long)tr.health.rx_frames,
             (unsigned long long)tr.health.rx_overflow, can_bus_state_name(tr.health.state), wall,
             realtime ? "true" : "false", sim_state.valve_timeouts, (unsigned long long)nodes.ticks_caught_up,
             s->counter_errors, (unsigned long long)ff.counts.corrupted, (unsigned long long)ff.counts.dropped,
             (unsigned long long)ff.counts.duplicated, rate, jitter * 1e3, rs.max_dev * 1e3, rs.overruns, exit_code);
    if (!quiet) {
        fprintf(stderr, "hyq_sim: %u ticks, %u frames rejected, %.1f s wall", nodes.tick, hyq_can_rejected(s), wall);
        if (realtime)
            fprintf(stderr, ", %.2f Hz achieved, period jitter %.3f ms (max deviation %.3f ms), %ld overruns", rate,
                    jitter * 1e3, rs.max_dev * 1e3, rs.overruns);
        fprintf(stderr, "\n");
    }
    if (stats_path) {
        FILE *fp = fopen(stats_path, "w");
        if (!fp || fprintf(fp, "%s\n", line) < 0 || fclose(fp) != 0)
            fprintf(stderr, "hyq_sim: cannot write %s\n", stats_path);
    }
    can_sim_nodes_free(&nodes);
    can_close(&tr);
    return exit_code;
}
