#include "trial_summary.h"

const char *const TRIAL_PHASE_NAMES[3] = { "train", "closing", "test" };

static void fault_entry(json_out_t *j, unsigned code, long long tick, double dt)
{
    json_int(j, "code", (long long)code);
    json_string(j, "name", hyq_fault_name(code));
    json_int(j, "tick", tick);
    json_number(j, "t", (double)tick * dt);
}

void summary_controller_faults(json_out_t *j, const safety_t *s, double dt)
{
    /* Codes: firmware/fault_codes.h, docs/faults.md. */
    json_begin_array(j, "faults");
    if (s->trips > 0 || s->latched) {
        json_begin_object(j, NULL);
        fault_entry(j, (unsigned)s->fault, (long long)s->fault_tick, dt);
        json_bool(j, "latched", s->latched);
        json_end_object(j);
    }
    json_end_array(j);
    json_bool(j, "safe_mode", s->latched);
}

void summary_hal_health(json_out_t *j, const hal_health_t *hh, double dt)
{
    /* The valve watchdog (CMD_TIMEOUT) and, over the bus, BUS_OFF / FRAME_ERRORS /
     * SIM_LOST, each with its first tick. */
    json_begin_object(j, "hal_health");
    json_begin_array(j, "faults");
    for (int i = 0; i < hh->n_faults; i++) {
        json_begin_object(j, NULL);
        fault_entry(j, hh->faults[i].code, (long long)hh->faults[i].tick, dt);
        json_end_object(j);
    }
    json_end_array(j);
    if (hh->valve_timeouts >= 0)
        json_int(j, "valve_timeouts", (long long)hh->valve_timeouts);
    const struct { const char *key; uint64_t v; } counters[] = {
        { "frames_rejected", hh->frames_rejected },     { "frames_lost", hh->frames_lost },
        { "ticks_degraded", hh->ticks_degraded },       { "ticks_silent", hh->ticks_silent },
        { "frames_corrupted", hh->frames_corrupted },   { "frames_dropped", hh->frames_dropped },
        { "frames_duplicated", hh->frames_duplicated }, { "busoff_ticks", hh->busoff_ticks },
    };
    for (size_t i = 0; i < sizeof(counters) / sizeof(counters[0]); i++)
        json_int(j, counters[i].key, (long long)counters[i].v);
    json_end_object(j);
}

void summary_injected(json_out_t *j, const hal_fault_counts_t *fc, const cli_list_t *specs)
{
    json_begin_object(j, "injected");
    json_begin_array(j, "specs");
    for (int i = 0; i < specs->n; i++)
        json_string(j, NULL, specs->items[i]);
    json_end_array(j);
    const struct { const char *key; uint64_t v; } counters[] = {
        { "sensors_dropped", fc->sensors_dropped },         { "commands_dropped", fc->commands_dropped },
        { "sensors_duplicated", fc->sensors_duplicated },   { "commands_delayed", fc->commands_delayed },
        { "sensor_ticks_frozen", fc->sensor_ticks_frozen }, { "sensor_ticks_nan", fc->sensor_ticks_nan },
        { "push_ticks", fc->push_ticks },
    };
    for (size_t i = 0; i < sizeof(counters) / sizeof(counters[0]); i++)
        json_int(j, counters[i].key, (long long)counters[i].v);
    json_end_object(j);
}

void summary_phases(json_out_t *j, const trial_schedule_t *s, double dt)
{
    json_begin_object(j, "phases");
    if (s) {
        double t0 = 0.0;
        const uint32_t lens[3] = { s->train_ticks, s->closing_ticks, s->test_ticks };
        for (int p = 0; p < 3; p++) {
            json_begin_array(j, TRIAL_PHASE_NAMES[p]);
            json_number(j, NULL, t0);
            json_number(j, NULL, t0 + lens[p] * dt);
            json_end_array(j);
            t0 += lens[p] * dt;
        }
    }
    json_end_object(j);
}
