/* libFuzzer target: the CSV reader of ./hyq_elm.  Any input must give either a
 * table whose values are all finite or a one-line error; never a crash, a
 * leak or undefined behaviour. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "csv_reader.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const names[] = { "t", "u0", "u1", "u2", "u3", "y0", "y15" };
    FILE *f = fmemopen((void *)data, size, "r");
    if (!f)
        return 0;
    csv_table_t t;
    char err[256];
    if (csv_read(f, names, 7, &t, err, sizeof(err)) == 0) {
        for (long i = 0; i < t.rows * t.ncols; i++)
            if (!isfinite(t.data[i]))
                __builtin_trap();
        csv_free(&t);
    } else if (strchr(err, '\n') || err[0] == '\0') {
        __builtin_trap(); /* the message must be one non-empty line */
    }
    fclose(f);
    return 0;
}
