// bench_elm.cpp - median ns per call of the firmware ELM pieces and of the
// same math in the Eigen (double) reference, at the paper size M = N = 80.
// Prints one JSON object on stdout (the numpy figures are added by
// bench_elm_numpy.py in the same `make bench` run).
//
// Method: BATCH calls are timed together, REPS batches, the median batch
// divided by BATCH is reported -- the median rejects the batches disturbed
// by other processes on a shared machine.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "elm_ref.hpp"
#include "elm_test_synth.h"

namespace {
constexpr int BATCH = 50;
constexpr int REPS = 301;

template <class F>
double median_ns(F &&f)
{
    std::vector<double> t(REPS);
    for (int r = 0; r < REPS; r++) {
        auto t0 = std::chrono::steady_clock::now();
        for (int b = 0; b < BATCH; b++)
            f(r * BATCH + b);
        auto t1 = std::chrono::steady_clock::now();
        t[r] = std::chrono::duration<double, std::nano>(t1 - t0).count() / BATCH;
    }
    std::nth_element(t.begin(), t.begin() + REPS / 2, t.end());
    return t[REPS / 2];
}

elm_t fw;           // large (the host maxima): static, not on the stack
volatile float sink;
}  // namespace

int main()
{
    elm_config_t c;
    elm_config_default(&c);
    if (elm_init(&fw, &c) != 0)
        return 1;
    ElmRef ref(fw);

    // Realistic state: 10 s of synthetic trot training, and a pool of
    // hidden states / windows / targets to cycle through.
    constexpr int POOL = 1024;
    std::vector<float> grf(POOL * 4), tgt(POOL * 16), hid(POOL * 80), win(POOL * 320);
    float y[16];
    double yd[16];
    uint32_t ns = 1;
    for (long k = 0; k < 2500 + POOL; k++) {
        float g[4], t[16];
        synth_trot(k, 5.0, &ns, g, t);
        elm_step(&fw, g, t, 1, y);
        ref.step(g, t, true, yd);
        if (k >= 2500) {
            long p = k - 2500;
            std::copy(g, g + 4, &grf[p * 4]);
            std::copy(t, t + 16, &tgt[p * 16]);
            std::copy(fw.h, fw.h + 80, &hid[p * 80]);
            std::copy(tap_buffer_window(&fw.buffer), tap_buffer_window(&fw.buffer) + 320,
                      &win[p * 320]);
        }
    }

    float h[80];
    const double fw_forward = median_ns([&](int i) {
        elm_hidden_from_window(&fw, &win[(i % POOL) * 320], h);
        rls_predict(&fw.rls, h, y);
        sink = y[0];
    });
    // Training continues while measuring; the state stays realistic.
    const double fw_rls = median_ns([&](int i) {
        int p = i % POOL;
        rls_update(&fw.rls, &hid[p * 80], &tgt[p * 16]);
    });
    const double fw_predict_tick = median_ns([&](int i) {
        elm_step(&fw, &grf[(i % POOL) * 4], nullptr, 0, y);
        sink = y[0];
    });
    const double fw_train_tick = median_ns([&](int i) {
        int p = i % POOL;
        elm_step(&fw, &grf[p * 4], &tgt[p * 16], 1, y);
        sink = y[0];
    });

    // Eigen, double: the same pieces.
    std::vector<Eigen::VectorXd> xs(POOL), hs(POOL), ts(POOL);
    for (int p = 0; p < POOL; p++) {
        xs[p] = Eigen::Map<Eigen::VectorXf>(&win[p * 320], 320).cast<double>();
        hs[p] = Eigen::Map<Eigen::VectorXf>(&hid[p * 80], 80).cast<double>();
        ts[p] = Eigen::Map<Eigen::VectorXf>(&tgt[p * 16], 16).cast<double>();
    }
    Eigen::VectorXd he(80), ye(16);
    const double eig_forward = median_ns([&](int i) {
        ref.hidden(xs[i % POOL], he);
        ye.noalias() = ref.W().transpose() * he;
        sink = (float)ye(0);
    });
    const double eig_rls = median_ns([&](int i) { ref.rls_update(hs[i % POOL], ts[i % POOL]); });

    std::printf("{\n"
                "  \"elm_fw_forward_ns\": %.1f,\n"
                "  \"elm_fw_rls_update_ns\": %.1f,\n"
                "  \"elm_fw_predict_tick_ns\": %.1f,\n"
                "  \"elm_fw_train_tick_ns\": %.1f,\n"
                "  \"elm_eigen_forward_ns\": %.1f,\n"
                "  \"elm_eigen_rls_update_ns\": %.1f\n"
                "}\n",
                fw_forward, fw_rls, fw_predict_tick, fw_train_tick, eig_forward, eig_rls);
    return 0;
}
