// elm_ref.hpp - double-precision Eigen reference of the firmware ELM + RLS
// (firmware/elm.h), written from the math in docs/network.md, not from the C:
// plain textbook RLS on a dense P (no factorisation), a shifted delay vector,
// double scalers.  Weights are copied from an initialised elm_t so both see
// the same network.  Test / benchmark code only.
#pragma once

#include <Eigen/Dense>

extern "C" {
#include "elm.h"
}

class ElmRef {
public:
    explicit ElmRef(const elm_t &fw);

    // One tick, same contract as elm_step (target may be nullptr when !train).
    void step(const float grf[4], const float *target, bool train, double y_out[16]);

    // Pieces, for the benchmark and tests.
    void hidden(const Eigen::VectorXd &x, Eigen::VectorXd &h) const;  // h = tanh(b + W_in x)
    void rls_update(const Eigen::VectorXd &h, const Eigen::VectorXd &y);  // textbook RLS

    const Eigen::MatrixXd &P() const { return P_; }
    const Eigen::MatrixXd &W() const { return W_; }
    const Eigen::VectorXd &h() const { return h_; }

private:
    void scale_inputs(const double *x, double *xs) const;

    elm_config_t cfg_;
    int taps_, hidden_;
    Eigen::MatrixXd Win_;      // hidden x (4 taps), column 4 t + i = input i, t ticks ago
    Eigen::VectorXd b_;        // folded bias input
    Eigen::MatrixXd W_;        // hidden x 16 readout
    Eigen::MatrixXd P_;        // hidden x hidden
    Eigen::VectorXd X_;        // delay vector, newest first
    Eigen::VectorXd h_;
    Eigen::MatrixXd bin_hist_; // window x 4 raw GRFs for the binary input mode
    int bin_head_ = 0;
    double xmin_[4], xmax_[4], ymin_[16], ymax_[16];
};
