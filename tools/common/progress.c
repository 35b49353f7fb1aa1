#include "progress.h"

#include <stdio.h>
#include <time.h>
#include <unistd.h>

double wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void progress_init(progress_t *p, int quiet)
{
    p->enabled = !quiet && isatty(STDERR_FILENO);
    p->last_permille = -1;
    p->start_wall = wall_seconds();
}

void progress_update(progress_t *p, double done, const char *label)
{
    if (!p->enabled)
        return;
    int permille = (int)(done * 1000.0);
    if (permille == p->last_permille)
        return;
    p->last_permille = permille;
    const int width = 30;
    int fill = (int)(done * width);
    char bar[64];
    for (int i = 0; i < width; i++)
        bar[i] = i < fill ? '#' : '.';
    bar[width] = '\0';
    fprintf(stderr, "\r[%s] %5.1f%% %s  ", bar, done * 100.0, label);
    fflush(stderr);
}

void progress_end(progress_t *p)
{
    if (p->enabled)
        fputc('\n', stderr);
}
