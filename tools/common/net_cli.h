/*
 * net_cli.h - the reflex network's command-line options, written once for
 * both programs that build one (hyq_ctrl, hyq_elm): one cli_option_t row
 * each.  The destinations are the programs' own (uint64_t, double, int:
 * what the parser writes); they turn them into elm_config_t.
 */
#ifndef HYQ_NET_CLI_H
#define HYQ_NET_CLI_H

#include "cli.h"
#include "elm.h"

#define NET_OPT_HIDDEN(U64)                                                                                \
    { "hidden", CLI_UINT, (U64), 1, ELM_MAX_HIDDEN, NULL, "hidden tanh neurons N", NULL, "hidden", 0, NULL }
#define NET_OPT_TAPS(U64)                                                                                  \
    { "taps", CLI_UINT, (U64), 1, ELM_MAX_TAPS, NULL, "time-buffer length M [ticks of GRF history]", NULL, \
      "taps", 0, NULL }
#define NET_OPT_ALPHA(DBL)                                                                                 \
    { "alpha", CLI_DOUBLE, (DBL), 1e-9, 1e9, NULL, "RLS regulariser, P0 = I/alpha", NULL, "alpha", 0, NULL }
#define NET_OPT_SEED(NAME, U64)                                                                            \
    { (NAME), CLI_UINT, (U64), 0, 4294967295.0, NULL, "seed of the network's random input weights", NULL,  \
      "net_seed", 0, NULL }
/* The index is the elm_input_mode_t. */
#define NET_OPT_INPUT_MODE(INT)                                                                            \
    { "input-mode", CLI_CHOICE, (INT), 0, 0, "grf|grf-binary",                                             \
      "network inputs: the GRFs (the paper) or binarised GRFs (the robot's code)", NULL, "input_mode", 0, NULL }

#endif
