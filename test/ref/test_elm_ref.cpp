// test_elm_ref.cpp - the firmware ELM (float32, U-D RLS) against the Eigen
// double reference (dense textbook RLS) with the same weights and inputs:
// a long synthetic-trot run (400 s training = 1e5 RLS updates, then 60 s of
// prediction), both input modes.  Passes if every prediction of every tick
// agrees within TOL of the target range (documented in docs/network.md).
// Exit status 0 = pass; prints the measured deviations.
#include <cmath>
#include <cstdio>

#include "elm_ref.hpp"
#include "elm_test_synth.h"

namespace {
constexpr double TOL = 1e-4;            // max |yhat_fw - yhat_ref| / target range
constexpr long TRAIN = 100000, TEST = 15000;

elm_t fw;

bool run(elm_input_mode_t mode, float bias, const char *name)
{
    elm_config_t c;
    elm_config_default(&c);
    c.input_mode = mode;
    c.bias = bias;
    if (elm_init(&fw, &c) != 0) {
        std::printf("FAIL %s: elm_init\n", name);
        return false;
    }
    ElmRef ref(fw);
    uint32_t ns = 21;
    float g[4], y[16], yf[16];
    double yr[16], lo = INFINITY, hi = -INFINITY, dtrain = 0.0, dtest = 0.0;
    synth_nrmse_t m = {0, 0, 0, 0};
    for (long k = 0; k < TRAIN + TEST; k++) {
        synth_trot(k, 5.0, &ns, g, y);
        const bool train = k < TRAIN;
        elm_step(&fw, g, train ? y : nullptr, train, yf);
        ref.step(g, train ? y : nullptr, train, yr);
        for (int o = 0; o < 16; o++) {
            if (train) { lo = std::fmin(lo, y[o]); hi = std::fmax(hi, y[o]); }
            if (!std::isfinite(yf[o])) {
                std::printf("FAIL %s: non-finite prediction at tick %ld\n", name, k);
                return false;
            }
            const double d = std::fabs((double)yf[o] - yr[o]);
            double &dm = train ? dtrain : dtest;
            dm = std::fmax(dm, d);
        }
        if (!train)
            synth_nrmse_add(&m, y, yf, 16);
    }
    const double range = hi - lo;
    const bool ok = dtrain / range < TOL && dtest / range < TOL;
    std::printf("%s %-10s max|fw-ref|/range: training %.2e, prediction %.2e (tol %.0e); "
                "fw NRMSE after training %.4f\n",
                ok ? "ok  " : "FAIL", name, dtrain / range, dtest / range, TOL, synth_nrmse(&m));
    return ok;
}
}  // namespace

int main()
{
    bool ok = run(ELM_INPUT_GRF, 0.0f, "grf");
    ok = run(ELM_INPUT_GRF_BINARY, 0.5f, "grf-binary") && ok;
    return ok ? 0 : 1;
}
