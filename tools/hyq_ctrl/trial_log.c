#include "trial_log.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/eventlog.h>
#include "hyq_trial_t.h"

struct trial_log {
    lcm_eventlog_t *log;
    int64_t events;
    uint32_t since_flush;
    uint8_t buf[4096];
};

trial_log_t *trial_log_open(const char *path, char *err, size_t errlen)
{
    trial_log_t *l = calloc(1, sizeof(*l));
    if (!l) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    l->log = lcm_eventlog_create(path, "w");
    if (!l->log) {
        snprintf(err, errlen, "cannot write %s: %s", path, strerror(errno));
        free(l);
        return NULL;
    }
    return l;
}

static int write_event(trial_log_t *l, const char *channel, int64_t sim_us, void *data, int len)
{
    lcm_eventlog_event_t ev;
    memset(&ev, 0, sizeof(ev));
    ev.eventnum = l->events++;
    ev.timestamp = sim_us;
    ev.channellen = (int32_t)strlen(channel);
    ev.datalen = len;
    ev.channel = (char *)channel;
    ev.data = data;
    return lcm_eventlog_write_event(l->log, &ev) == 0 ? 0 : -EIO;
}

int trial_log_json(trial_log_t *l, const char *channel, int64_t sim_us, const char *json)
{
    hyq_trial_t msg = { .utime = sim_us, .json = (char *)json };
    int len = hyq_trial_t_encoded_size(&msg);
    uint8_t *data = malloc((size_t)len);
    if (!data)
        return -ENOMEM;
    hyq_trial_t_encode(data, 0, len, &msg);
    int rc = write_event(l, channel, sim_us, data, len);
    free(data);
    fflush(l->log->f);
    return rc;
}

int trial_log_tick(trial_log_t *l, int64_t sim_us, const hyq_tick_t *rec)
{
    int len = hyq_tick_t_encoded_size(rec);
    if (len > (int)sizeof(l->buf))
        return -EMSGSIZE;
    hyq_tick_t_encode(l->buf, 0, len, rec);
    int rc = write_event(l, "HYQ_TICK", sim_us, l->buf, len);
    if (++l->since_flush >= TRIAL_LOG_FLUSH_TICKS) {
        fflush(l->log->f);
        l->since_flush = 0;
    }
    return rc;
}

void trial_log_close(trial_log_t *l)
{
    if (!l)
        return;
    lcm_eventlog_destroy(l->log);
    free(l);
}
