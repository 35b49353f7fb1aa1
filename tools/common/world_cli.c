#include "world_cli.h"

#include <math.h>
#include <stdio.h>

int world_cli_finish(world_options_t *w, char *err, size_t errlen)
{
    const double substeps = HYQ_TICK_S / w->physics_dt;
    if (fabs(substeps - round(substeps)) > 1e-6) {
        snprintf(err, errlen, "--physics-dt: %g does not divide the %g s control tick", w->physics_dt, HYQ_TICK_S);
        return -1;
    }
    w->substeps = (int)lround(substeps);
    world_options_draw_spread(w, w->seed);
    return 0;
}
