#include "trial_log.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lcm/eventlog.h>
#include <openssl/evp.h>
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
    if (!path)
        return l;   /* --no-log: the events counted, not written */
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
    if (!l->log) {
        l->events++;
        return 0;
    }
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
    if (!l->log)
        return write_event(l, channel, sim_us, NULL, 0);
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
    if (!l->log)
        return write_event(l, "HYQ_TICK", sim_us, NULL, 0);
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
    if (l->log)
        lcm_eventlog_destroy(l->log);
    free(l);
}

trial_log_pos_t trial_log_position(trial_log_t *l)
{
    if (!l->log)
        return (trial_log_pos_t){ .bytes = 0u, .events = l->events };
    fflush(l->log->f);
    const long at = ftell(l->log->f);
    return (trial_log_pos_t){ .bytes = at < 0 ? 0u : (uint64_t)at, .events = l->events };
}

/* Bytes [from, to) of path through the digest, and into out when it is not NULL. */
static int copy_range(const char *path, uint64_t from, uint64_t to, FILE *out, uint8_t digest[32], char *err,
                      size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "cannot read the trial log %s: %s", path, strerror(errno));
        return -1;
    }
    EVP_MD_CTX *md = EVP_MD_CTX_new();
    int rc = md && EVP_DigestInit_ex(md, EVP_sha256(), NULL) == 1 && fseek(f, (long)from, SEEK_SET) == 0 ? 0 : -1;
    static uint8_t buf[1 << 16];
    for (uint64_t left = to - from; rc == 0 && left > 0;) {
        const size_t want = left < sizeof(buf) ? (size_t)left : sizeof(buf);
        const size_t got = fread(buf, 1, want, f);
        if (got == 0) {
            rc = -1;
            break;
        }
        EVP_DigestUpdate(md, buf, got);
        if (out && fwrite(buf, 1, got, out) != got)
            rc = -1;
        left -= got;
    }
    unsigned n = 0;
    if (rc == 0)
        EVP_DigestFinal_ex(md, digest, &n);
    else
        snprintf(err, errlen, "the trial log %s is shorter than its %llu bytes (or cannot be copied)", path,
                 (unsigned long long)to);
    EVP_MD_CTX_free(md);
    fclose(f);
    return rc;
}

int trial_log_digest(const char *path, uint64_t from, uint64_t to, uint8_t digest[32], char *err, size_t errlen)
{
    return copy_range(path, from, to, NULL, digest, err, errlen);
}

int trial_log_continue(trial_log_t *l, const char *path, uint64_t from, uint64_t to, int64_t events,
                       const uint8_t digest[32], char *err, size_t errlen)
{
    if (!l->log) {   /* --no-log: nothing to continue, the count goes on */
        l->events = events;
        return 0;
    }
    uint8_t got[32];
    fflush(l->log->f);
    const long start = ftell(l->log->f);
    if (copy_range(path, from, to, l->log->f, got, err, errlen) != 0)
        return -1;
    if (memcmp(got, digest, sizeof(got)) != 0) {
        snprintf(err, errlen, "the trial log %s changed since the checkpoint (its SHA-256 differs)", path);
        fflush(l->log->f);
        if (start >= 0 && ftruncate(fileno(l->log->f), start) == 0)
            fseek(l->log->f, start, SEEK_SET);
        return -1;
    }
    fflush(l->log->f);
    l->events = l->log->eventcount = events;   /* lcm numbers the events itself */
    return 0;
}
