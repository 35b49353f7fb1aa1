/*
 * csv_reader.h - strict reader for the ./hyq_elm input: a header naming the
 * columns, then one row of numbers per tick.  Host-only (uses the heap).
 */
#ifndef HYQ_ELM_CSV_READER_H
#define HYQ_ELM_CSV_READER_H

#include <stdio.h>

#define CSV_MAX_COLS 64

typedef struct {
    int ncols;                 /* wanted columns */
    double *data;              /* rows x ncols, row-major, in wanted-column order */
    long rows;
} csv_table_t;

/* Read `in` and keep the columns named in `names` (ncols of them, any order
 * in the file; other columns are ignored).  Returns 0, or -1 with a one-line
 * message in err (naming the line) for a missing column, a short row, a
 * non-number or a non-finite value. */
int  csv_read(FILE *in, const char *const *names, int ncols, csv_table_t *t,
              char *err, size_t errlen);
void csv_free(csv_table_t *t);

#endif
