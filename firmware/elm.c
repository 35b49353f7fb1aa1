/*
 * elm.c - ELM reflex network: pre-processing, scaling, time buffer, random
 * tanh layer, RLS-trained readout.  See elm.h and docs/network.md.
 */
#include "elm.h"

#include <errno.h>
#include <math.h>

#include "linalg_small.h"
#include "rng.h"

static int w_in_index(const elm_t *e, int n, int k)
{
    return ((n / ELM_BLOCK) * e->fan_in + k) * ELM_BLOCK + n % ELM_BLOCK;
}

void elm_config_default(elm_config_t *c)
{
    c->taps = 80;
    c->hidden = 80;
    c->alpha = 1.0f;
    c->seed = 12u;                 /* the original code's random_state */
    c->input_mode = ELM_INPUT_GRF;
    c->input_lo = -1.5f;
    c->input_hi = 1.5f;
    c->w_in_range = 0.0f;
    c->w_in_gain = 1.0f;
    c->bias = 0.0f;
    c->scale_targets = 1;
    c->target_lo = -1.0f;
    c->target_hi = 1.0f;
    c->w_out_init = 0.0f;
    c->binary_window = 11;
    c->binary_threshold = 60.0f;
    c->binary_high = 60.0f;
}

static int config_ok(const elm_config_t *c)
{
    return c->taps >= 1 && c->taps <= ELM_MAX_TAPS &&
           c->hidden >= 1 && c->hidden <= ELM_MAX_HIDDEN &&
           c->alpha > 0.0f && isfinite(c->alpha) &&
           (c->input_mode == ELM_INPUT_GRF || c->input_mode == ELM_INPUT_GRF_BINARY) &&
           c->input_lo < c->input_hi && isfinite(c->input_lo) && isfinite(c->input_hi) &&
           c->w_in_range >= 0.0f && isfinite(c->w_in_range) &&
           (c->w_in_range > 0.0f || (c->w_in_gain > 0.0f && isfinite(c->w_in_gain))) &&
           isfinite(c->bias) &&
           (!c->scale_targets || (c->target_lo < c->target_hi &&
                                  isfinite(c->target_lo) && isfinite(c->target_hi))) &&
           c->w_out_init >= 0.0f && isfinite(c->w_out_init) &&
           c->binary_window >= 1 && c->binary_window <= GRF_BIN_MAX_WINDOW &&
           isfinite(c->binary_threshold) && isfinite(c->binary_high);
}

int elm_init(elm_t *e, const elm_config_t *c)
{
    if (!config_ok(c))
        return -EINVAL;
    e->cfg = *c;
    const int nh = c->hidden;
    e->fan_in = c->taps * ELM_NUM_INPUTS;
    e->ticks = e->train_ticks = e->skipped_updates = 0;

    if (grf_binarizer_init(&e->binarizer, c->binary_window, c->binary_threshold,
                           c->binary_high) != 0 ||
        minmax_init(&e->x_scaler, ELM_NUM_INPUTS, c->input_lo, c->input_hi) != 0 ||
        minmax_init(&e->y_scaler, ELM_NUM_OUTPUTS,
                    c->scale_targets ? c->target_lo : -1.0f,
                    c->scale_targets ? c->target_hi : 1.0f) != 0 ||
        tap_buffer_init(&e->buffer, c->taps, ELM_NUM_INPUTS) != 0 ||
        rls_init(&e->rls, nh, ELM_NUM_OUTPUTS, c->alpha) != 0)
        return -EINVAL;

    float a = c->w_in_range;
    if (!(a > 0.0f)) {
        float xmax = fmaxf(fabsf(c->input_lo), fabsf(c->input_hi));
        a = c->w_in_gain * sqrtf(3.0f / (float)e->fan_in) / xmax;
    }

    /* Draw order is fixed (unit-major, then inputs newest tap first), whatever
     * the storage layout, so a seed means the same network everywhere. */
    rng_t rng;
    rng_seed(&rng, c->seed);
    for (int i = 0; i < ELM_MAX_FAN_IN * ELM_HIDDEN_PAD; i++)
        e->w_in[i] = 0.0f;
    for (int n = 0; n < nh; n++)
        for (int k = 0; k < e->fan_in; k++)
            e->w_in[w_in_index(e, n, k)] = rng_uniform(&rng, -a, a);
    /* Bias input: one weight per tap and unit, as if it went through the buffer. */
    for (int n = 0; n < nh; n++) {
        float s = 0.0f;
        for (int t = 0; t < c->taps; t++)
            s += rng_uniform(&rng, -a, a);
        e->b_hidden[n] = c->bias * s;
        e->h[n] = 0.0f;
    }
    if (c->w_out_init > 0.0f)
        for (int n = 0; n < nh; n++)
            for (int o = 0; o < ELM_NUM_OUTPUTS; o++)
                e->rls.w[n * RLS_MAX_OUT + o] = rng_uniform(&rng, 0.0f, c->w_out_init);
    return 0;
}

float elm_input_weight(const elm_t *e, int n, int k)
{
    return e->w_in[w_in_index(e, n, k)];
}

void elm_set_input_weight(elm_t *e, int n, int k, float w)
{
    e->w_in[w_in_index(e, n, k)] = w;
}

void elm_hidden_from_window(const elm_t *e, const float *window, float *h)
{
    const int nh = e->cfg.hidden, fan_in = e->fan_in;
    for (int n0 = 0; n0 < nh; n0 += ELM_BLOCK) {
        /* ELM_BLOCK running sums fed by one contiguous stream of weights; the
         * summation order is fixed, so the result does not depend on the vector width. */
        float acc[ELM_BLOCK];
        for (int j = 0; j < ELM_BLOCK; j++)
            acc[j] = 0.0f;
        const float *wb = &e->w_in[(n0 / ELM_BLOCK) * fan_in * ELM_BLOCK];
        for (int k = 0; k < fan_in; k++) {
            const float xk = window[k];
            const float *wk = &wb[k * ELM_BLOCK];
            for (int j = 0; j < ELM_BLOCK; j++)
                acc[j] += wk[j] * xk;
        }
        const int nb = nh - n0 < ELM_BLOCK ? nh - n0 : ELM_BLOCK;
        for (int j = 0; j < nb; j++)
            h[n0 + j] = tanhf(e->b_hidden[n0 + j] + acc[j]);
    }
}

void elm_step(elm_t *e, const float grf[4], const float *target, int train, float y_out[16])
{
    float x[ELM_NUM_INPUTS], xs[ELM_NUM_INPUTS];
    if (e->cfg.input_mode == ELM_INPUT_GRF_BINARY) {
        grf_binarizer_step(&e->binarizer, grf, x);
    } else {
        for (int i = 0; i < ELM_NUM_INPUTS; i++)
            x[i] = grf[i];
    }
    if (train)
        minmax_fit(&e->x_scaler, x);
    minmax_transform(&e->x_scaler, x, xs);
    tap_buffer_push(&e->buffer, xs);
    elm_hidden_from_window(e, tap_buffer_window(&e->buffer), e->h);

    float ys[ELM_NUM_OUTPUTS];
    if (train && target) {
        if (vec_all_finite(target, ELM_NUM_OUTPUTS)) {
            float ts[ELM_NUM_OUTPUTS];
            if (e->cfg.scale_targets) {
                minmax_fit(&e->y_scaler, target);
                minmax_transform(&e->y_scaler, target, ts);
            } else {
                for (int o = 0; o < ELM_NUM_OUTPUTS; o++)
                    ts[o] = target[o];
            }
            (void)rls_update(&e->rls, e->h, ts);
            e->train_ticks++;
        } else {
            e->skipped_updates++;
        }
    } else if (train) {
        e->skipped_updates++;
    }
    rls_predict(&e->rls, e->h, ys);
    if (e->cfg.scale_targets) {
        minmax_inverse(&e->y_scaler, ys, y_out);
    } else {
        for (int o = 0; o < ELM_NUM_OUTPUTS; o++)
            y_out[o] = ys[o];
    }
    e->ticks++;
}
