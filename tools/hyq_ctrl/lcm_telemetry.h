/*
 * lcm_telemetry.h - live telemetry of hyq_ctrl on LCM (--lcm-url=URL): the
 * same events as the trial log (hal/lcmtypes: hyq.tick_t on HYQ_TICK every
 * tick, hyq.trial_t JSON on HYQ_TRIAL and HYQ_SUMMARY), so lcm-logger records
 * a trial in the trial-log format and lcm-spy shows it live.  Any LCM
 * provider: udpm://239.255.76.67:7667?ttl=0 (live), file://PATH?mode=w,
 * memq:// (tests).
 */
#ifndef HYQ_LCM_TELEMETRY_H
#define HYQ_LCM_TELEMETRY_H

#include <stddef.h>
#include <stdint.h>

#include "hyq_tick_t.h"

typedef struct lcm_telemetry lcm_telemetry_t;

/* NULL with a message in err if the URL cannot be opened. */
lcm_telemetry_t *lcm_telemetry_open(const char *url, char *err, size_t errlen);
int  lcm_telemetry_tick(lcm_telemetry_t *t, const hyq_tick_t *rec);
int  lcm_telemetry_json(lcm_telemetry_t *t, const char *channel, int64_t utime, const char *json);
void lcm_telemetry_close(lcm_telemetry_t *t);
/* 1 for a provider with live receivers that can fall behind and drop
 * (udpm://, tcpq://, ...); 0 for file:// and memq://. */
int  lcm_telemetry_may_drop(const char *url);

#endif
