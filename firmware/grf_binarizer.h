/*
 * grf_binarizer.h - contact detection used by the original robot experiments
 * (docs/reference/paper.md §9.2): per foot, the mean of the last `window` vertical GRF
 * samples (current one included; the history starts at zero) is compared
 * with `threshold`; the output is `high` above it and 0 otherwise.
 * The ELM uses it as an optional pre-processing stage in front of the same
 * scaler / time buffer / hidden layer / readout.
 */
#ifndef HYQ_GRF_BINARIZER_H
#define HYQ_GRF_BINARIZER_H

#define GRF_BIN_MAX_WINDOW 32
#define GRF_BIN_CHANNELS   4

typedef struct {
    int   window;
    float threshold;          /* [N] */
    float high;               /* output value for "contact" (the original used 60) */
    int   head;
    float hist[GRF_BIN_CHANNELS][GRF_BIN_MAX_WINDOW];
} grf_binarizer_t;

/* 0, or -EINVAL for a window outside [1, GRF_BIN_MAX_WINDOW]. */
int  grf_binarizer_init(grf_binarizer_t *b, int window, float threshold, float high);
/* Push the 4 raw GRFs [N] and write the 4 binarised values. */
void grf_binarizer_step(grf_binarizer_t *b, const float grf[GRF_BIN_CHANNELS],
                        float out[GRF_BIN_CHANNELS]);

#endif
