/* progress.h - a one-line progress bar on stderr, only on a terminal. */
#ifndef HYQ_PROGRESS_H
#define HYQ_PROGRESS_H

typedef struct {
    int enabled;
    int last_permille;
    double start_wall;
} progress_t;

void progress_init(progress_t *p, int quiet);
/* done in [0, 1]; label: a short status (phase, time). */
void progress_update(progress_t *p, double done, const char *label);
void progress_end(progress_t *p);
double wall_seconds(void);

#endif
