/*
 * cli.h - the host programs' option tables and the one parser for them.
 *
 * A program writes each option once, as one row of its table, and the row
 * binds the field the option sets, as PX4's parameter files or ArduPilot's
 * var_info do: the firmware configuration's (hyq_ctrl_config_t), the world's
 * (world_options_t) or the program's own, in that field's C type, with the
 * scale from the command line's unit to the field's (seconds to ticks,
 * milliseconds to seconds), the range, the help and where the value is
 * echoed (its JSON key, its group).  The parser writes the field; --help
 * shows each default from the field, in the command line's unit; the JSON
 * echo (the trial log's options record, the head and the groups of
 * summary.json) reads the fields back the same way.  Adding an option is one
 * row plus the code that uses its field.
 *
 * Every option is --name=VALUE (or --name VALUE); flags take no value.
 * Errors are one line naming the option; the caller exits with status 2.
 */
#ifndef HYQ_CLI_H
#define HYQ_CLI_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "json_out.h"

/* What the command line takes. */
typedef enum {
    CLI_FLAG,   /* --name, no value: the int field becomes 1 */
    CLI_REAL,   /* a number, field = value * scale: a float or double, or a count of ticks (rounded) */
    CLI_COUNT,  /* a non-negative integer into an integer field */
    CLI_CHOICE, /* one of "a|b|c": its index into an integer or enum field */
    CLI_STRING, /* a non-empty string: the field points at it */
    CLI_LIST,   /* a repeatable string */
    CLI_VECTOR, /* "x,y,z": one real per element of the field (CLI_F32N) */
} cli_kind_t;

/* The bound field: where, and its C type. */
typedef enum { CLI_T_F64, CLI_T_F32, CLI_T_INT, CLI_T_STR, CLI_T_LIST } cli_type_t;
typedef struct {
    void *p;
    cli_type_t type;
    unsigned size;  /* CLI_T_INT: its width in bytes (an unsigned integer or an enum) */
    unsigned count; /* consecutive elements: CLI_REAL sets each to the value, CLI_VECTOR one each */
} cli_field_t;

/* The field of a row, checked against its C type at compile time. */
#define CLI_F64(ptr) { _Generic((ptr), double *: (ptr)), CLI_T_F64, sizeof(double), 1 }
#define CLI_F32(ptr) { _Generic((ptr), float *: (ptr)), CLI_T_F32, sizeof(float), 1 }
#define CLI_F32N(ptr, n) { _Generic((ptr), float *: (ptr)), CLI_T_F32, sizeof(float), (n) }
/* An integer or enum field of any width ("| 0" refuses anything else). */
#define CLI_INT(ptr) { (ptr), CLI_T_INT, sizeof(*(ptr)) + 0 * sizeof(*(ptr) | 0), 1 }
#define CLI_STR(ptr) { _Generic((ptr), const char **: (ptr)), CLI_T_STR, sizeof(char *), 1 }
#define CLI_LST(ptr) { _Generic((ptr), cli_list_t *: (ptr)), CLI_T_LIST, sizeof(cli_list_t), 1 }

#define CLI_LIST_MAX 8
typedef struct {
    const char *items[CLI_LIST_MAX];
    int n;
} cli_list_t;

/* Where a row's value is echoed. */
typedef enum {
    CLI_ECHO_NONE = 0, /* not echoed */
    CLI_ECHO_RECORD,   /* the options record (the trial log's HYQ_TRIAL event) */
    CLI_ECHO_SUMMARY,  /* the record and the head of summary.json */
} cli_echo_t;

typedef struct {
    const char *name;         /* without the leading "--"; NULL: no option, the echo of a value the program
                               * derived from others (e.g. a file's name and header) */
    cli_kind_t kind;
    cli_field_t field;        /* what it sets: CLI_F64(&x), CLI_F32(&x), CLI_INT(&x), ... */
    double scale;             /* CLI_REAL: field = value * scale (0: 1), e.g. HYQ_TICK_HZ for s -> ticks */
    double min, max;          /* range of numbers (inclusive), in the command line's unit */
    const char *choices;      /* CLI_CHOICE: "a|b|c", the index is stored */
    const char *help;         /* what it does; --help appends "(default ...)" */
    cli_echo_t echo;          /* where its value is echoed, under the key json */
    const char *json;
    const char *group;        /* NULL: a member of the echo itself; else of the object of this name */
    const char *json_given;   /* CLI_STRING: echoed as "json_given": given or not, then json only if given */
    int *seen;                /* optional: set to 1 when given */
    const char *default_text; /* optional: the default in words, where the value would not say it ("" = none) */
    /* optional: the tick from which the option acts on the run (a field of
     * the configuration, e.g. the disturbance's start, or &CLI_ACTS_NEVER for
     * the program's own settings); NULL: from the start.  A run resumed from a
     * checkpoint may change only what acts from the checkpoint's tick on. */
    const uint32_t *acts_from;
} cli_option_t;

/* acts_from of the options that never change the run (output, display, pacing). */
extern const uint32_t CLI_ACTS_NEVER;

/* Parses argv[1..]; returns 0, 1 for --help or -h anywhere (nothing is set
 * then, so the usage can show the defaults), or -1 with a one-line message
 * in err. */
int cli_parse(int argc, char **argv, const cli_option_t *opts, size_t n, char *err, size_t errlen);
void cli_usage(FILE *out, const char *prog, const char *summary, const cli_option_t *opts, size_t n);
/* The echo, in table order, each value read from its field in the command
 * line's unit (a choice as its name).  CLI_ECHO_RECORD: every echoed row, a
 * group's rows as one object where its first row stands; CLI_ECHO_SUMMARY:
 * the rows of no group marked CLI_ECHO_SUMMARY. */
void cli_echo_json(json_out_t *j, const cli_option_t *opts, size_t n, cli_echo_t which);
/* Whether two rows of the same table, bound to two instances of its
 * structure, hold the same value (bit for bit; strings and lists by content). */
int cli_same_value(const cli_option_t *a, const cli_option_t *b);
/* The row an argument "--name[=value]" sets, or NULL; *value_follows: the
 * row takes a value and the argument has no "=" (the next one is it). */
const cli_option_t *cli_row_of(const cli_option_t *opts, size_t n, const char *arg, int *value_follows);
/* One group's rows as the object of that name. */
void cli_echo_group(json_out_t *j, const cli_option_t *opts, size_t n, const char *group);

#endif
