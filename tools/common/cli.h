/*
 * cli.h - the host programs' option tables and the one parser for them.
 *
 * A program writes each option once, as a row of its table: name, kind,
 * where the value goes, range, help, and optionally the key under which the
 * value is echoed as JSON.  The parser, --help (each option's default is the
 * value its destination holds before parsing, so a default is written only
 * where the program sets it) and the JSON echo (the options record of the
 * trial log, the head of summary.json) all come from that table.
 * Every option is --name=VALUE (or --name VALUE); flags take no value.
 * Errors are one line naming the option; the caller exits with status 2.
 */
#ifndef HYQ_CLI_H
#define HYQ_CLI_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "json_out.h"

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
    const char *help;        /* what it does; --help appends "(default ...)" */
    int *seen;               /* optional: set to 1 when given */
    const char *json;        /* optional: its key in the JSON echo (NULL: not echoed) */
    int summary;             /* 1: also echoed at the head of summary.json */
    const char *default_text;/* optional: the default in words, where the value would not say it ("" = none) */
} cli_option_t;

/* Parses argv[1..]; returns 0, 1 for --help or -h anywhere (nothing is set
 * then, so the usage can show the defaults), or -1 with a one-line message
 * in err. */
int cli_parse(int argc, char **argv, const cli_option_t *opts, size_t n, char *err, size_t errlen);
void cli_usage(FILE *out, const char *prog, const char *summary, const cli_option_t *opts, size_t n);
/* Writes "key": value for every option with a json key (summary_only: only
 * those marked summary), in table order; a choice as its name. */
void cli_echo_json(json_out_t *j, const cli_option_t *opts, size_t n, int summary_only);

#endif
