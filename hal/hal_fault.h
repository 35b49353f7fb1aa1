/*
 * hal_fault.h - fault injection between the controller and any HAL backend
 * (--fault=KIND:ARGS, repeatable).  A decorator: the wrapped backend does not
 * know.  Kinds (times in s of simulated time, probabilities in [0, 1]):
 *
 *   delay:TICKS[:AT[:FOR]]    commands reach the valves TICKS ticks late
 *   drop:PROB                 each tick the sensor update and, independently, the
 *                             command are lost with PROB (sensors: last values, not fresh)
 *   dup:PROB                  each tick the previous sensor update is delivered again
 *   freeze:SENSOR:AT:FOR      SENSOR (encoders|loadcells|imu) stops updating
 *   nan:SENSOR:AT             SENSOR reads NaN from AT on
 *   push:AT:NEWTONS:FOR[:AXIS] an external force on the trunk (AXIS x|y|z, default y)
 *   corrupt:PROB              bit flips in frames       } bus backends only
 *   busoff:AT:FOR             the CAN controller bus-off } (vbus, can:IFACE)
 *   kill-sim:AT               the simulator process dies }
 *   replay:AT[:FOR]           an attacker replays recorded frames (default FOR 1 s) }
 *
 * On a backend with frames (vbus, can:IFACE) drop and dup are handed to its
 * `inject` op too and act per frame (hal/can/can_frame_faults.h): a copy is
 * then rejected by the counter check, a lost frame leaves its group not fresh.
 *
 * Random choices come from their own stream seeded by --seed: a trial with
 * faults is as reproducible as one without.
 */
#ifndef HYQ_HAL_FAULT_H
#define HYQ_HAL_FAULT_H

#include <stddef.h>
#include <stdint.h>
#include "hal.h"

#define HAL_FAULT_MAX 8

typedef enum {
    HAL_FAULT_DELAY, HAL_FAULT_DROP, HAL_FAULT_DUP, HAL_FAULT_FREEZE, HAL_FAULT_NAN,
    HAL_FAULT_PUSH, HAL_FAULT_CORRUPT, HAL_FAULT_BUSOFF, HAL_FAULT_KILL_SIM, HAL_FAULT_REPLAY
} hal_fault_kind_t;

struct hal_fault_spec {
    hal_fault_kind_t kind;
    double prob;             /* drop, dup, corrupt */
    uint32_t ticks;          /* delay */
    uint32_t sensor_bit;     /* freeze, nan: HYQ_FRESH_* of the group */
    double at_s, for_s;      /* window; for_s < 0: to the end */
    double newtons;          /* push */
    int axis;                /* push: 0 x, 1 y, 2 z */
};

/* Parses "KIND:ARGS"; 0, or -1 with a one-line message. */
int hal_fault_parse(const char *text, hal_fault_spec_t *out, char *err, size_t errlen);

/* Wraps the open backend `inner` (which stays owned by the caller until
 * hal_close(outer), which closes it).  tick_s: the control period. */
int hal_fault_wrap(hal_t *outer, hal_t *inner, const hal_fault_spec_t *faults, int n, uint64_t seed,
                   double tick_s);

/* What the injector did, for summary.json. */
typedef struct {
    uint64_t sensors_dropped, commands_dropped, sensors_duplicated, commands_delayed;
    uint64_t sensor_ticks_frozen, sensor_ticks_nan, push_ticks;
} hal_fault_counts_t;
void hal_fault_counts(const hal_t *outer, hal_fault_counts_t *out);

#endif
