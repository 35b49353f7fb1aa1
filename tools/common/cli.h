/*
 * cli.h - a small table-driven command-line parser for the host programs.
 * Every option is --name=VALUE (or --name VALUE); flags take no value.
 * Errors are one line naming the option; the caller exits with status 2.
 */
#ifndef HYQ_CLI_H
#define HYQ_CLI_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

typedef enum { CLI_FLAG, CLI_DOUBLE, CLI_UINT, CLI_STRING, CLI_CHOICE, CLI_LIST } cli_kind_t;

#define CLI_LIST_MAX 8
/* CLI_LIST: a repeatable string option. */
typedef struct {
    const char *items[CLI_LIST_MAX];
    int n;
} cli_list_t;

typedef struct {
    const char *name;        /* without the leading "--" */
    cli_kind_t kind;
    void *dest;              /* int* (flag, choice), double*, uint64_t*, const char**, cli_list_t* */
    double min, max;         /* range for numbers (inclusive) */
    const char *choices;     /* CLI_CHOICE: "a|b|c", the index is stored */
    const char *help;
    int *seen;               /* optional: set to 1 when given */
} cli_option_t;

/* Parses argv[1..]; returns 0, 1 for --help (usage printed), or -1 with a
 * one-line message in err. */
int cli_parse(int argc, char **argv, const cli_option_t *opts, size_t n, char *err, size_t errlen);
void cli_usage(FILE *out, const char *prog, const char *summary, const cli_option_t *opts, size_t n);

#endif
