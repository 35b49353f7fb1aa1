/*
 * program.h - what every host program does the same way: where the
 * repository is (the directory of the executable), one-line messages, and
 * stopping cleanly on SIGINT/SIGTERM.
 */
#ifndef HYQ_PROGRAM_H
#define HYQ_PROGRAM_H

#include <stddef.h>

/* DIR/rel, DIR the executable's directory (the repository root, where make
 * puts the programs); "./rel" if it cannot be found. */
void program_path(char *buf, size_t len, const char *rel);
/* Control characters (a model loader's multi-line message, a newline in an
 * argument) become spaces: bad input is reported on one line. */
char *program_one_line(char *s);
/* From now on SIGINT and SIGTERM only set the stop flag. */
void program_catch_signals(void);
/* The signal that asked to stop, 0 while none did. */
int program_stop_signal(void);

#endif
