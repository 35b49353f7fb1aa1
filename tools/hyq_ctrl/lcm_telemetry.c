/* lcm_telemetry.c - publishes the trial log's events on LCM (see the header). */
#include "lcm_telemetry.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/lcm.h>
#include "hyq_trial_t.h"

struct lcm_telemetry {
    lcm_t *lcm;
};

lcm_telemetry_t *lcm_telemetry_open(const char *url, char *err, size_t errlen)
{
    lcm_telemetry_t *t = calloc(1, sizeof(*t));
    if (!t) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    t->lcm = lcm_create(url);
    if (!t->lcm) {
        snprintf(err, errlen,
                 "cannot open LCM provider '%s' (udpm:// needs a multicast route, see docs/hil.md; "
                 "file://PATH?mode=w and memq:// need none)",
                 url);
        free(t);
        return NULL;
    }
    return t;
}

int lcm_telemetry_tick(lcm_telemetry_t *t, const hyq_tick_t *rec)
{
    return hyq_tick_t_publish(t->lcm, "HYQ_TICK", rec) == 0 ? 0 : -EIO;
}

int lcm_telemetry_json(lcm_telemetry_t *t, const char *channel, int64_t utime, const char *json)
{
    hyq_trial_t msg = { .utime = utime, .json = (char *)json };
    return hyq_trial_t_publish(t->lcm, channel, &msg) == 0 ? 0 : -EIO;
}

void lcm_telemetry_close(lcm_telemetry_t *t)
{
    if (!t)
        return;
    lcm_destroy(t->lcm);
    free(t);
}

int lcm_telemetry_may_drop(const char *url)
{
    return strncmp(url, "file://", 7) != 0 && strncmp(url, "memq://", 7) != 0;
}
