// elm_ref.cpp - see elm_ref.hpp.
#include "elm_ref.hpp"

#include <cmath>
#include <limits>

namespace {
constexpr double kMinRange = 1e-6;   // same "no information" threshold as the firmware

// MinMax with the firmware's policy: clamp, non-finite or empty range -> mid-point.
double scale(double x, double mn, double mx, double lo, double hi)
{
    double range = mx - mn;
    if (!std::isfinite(x) || !(range > kMinRange))
        return 0.5 * (lo + hi);
    double v = lo + (x - mn) * (hi - lo) / range;
    return v < lo ? lo : (v > hi ? hi : v);
}
double unscale(double v, double mn, double mx, double lo, double hi)
{
    double range = mx - mn;
    if (!(range > kMinRange))
        return std::isfinite(mn) ? mn : 0.0;
    return mn + (v - lo) * range / (hi - lo);
}
}  // namespace

ElmRef::ElmRef(const elm_t &fw)
    : cfg_(fw.cfg), taps_(fw.cfg.taps), hidden_(fw.cfg.hidden)
{
    const int fan_in = 4 * taps_;
    Win_.resize(hidden_, fan_in);
    for (int n = 0; n < hidden_; n++)
        for (int k = 0; k < fan_in; k++)
            Win_(n, k) = elm_input_weight(&fw, n, k);
    b_.resize(hidden_);
    W_.resize(hidden_, 16);
    for (int n = 0; n < hidden_; n++) {
        b_(n) = fw.b_hidden[n];
        for (int o = 0; o < 16; o++)
            W_(n, o) = fw.rls.w[n * RLS_MAX_OUT + o];
    }
    P_ = Eigen::MatrixXd::Identity(hidden_, hidden_) / (double)cfg_.alpha;
    X_ = Eigen::VectorXd::Zero(fan_in);
    h_ = Eigen::VectorXd::Zero(hidden_);
    bin_hist_ = Eigen::MatrixXd::Zero(cfg_.binary_window, 4);
    const double inf = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 4; i++) { xmin_[i] = inf; xmax_[i] = -inf; }
    for (int i = 0; i < 16; i++) { ymin_[i] = inf; ymax_[i] = -inf; }
}

void ElmRef::hidden(const Eigen::VectorXd &x, Eigen::VectorXd &h) const
{
    h = (b_ + Win_ * x).array().tanh().matrix();
}

void ElmRef::rls_update(const Eigen::VectorXd &h, const Eigen::VectorXd &y)
{
    // P <- P - P h h^T P / (1 + h^T P h);  W <- W - (P h) e^T, e = W^T h - y (old W).
    const Eigen::VectorXd Ph = P_ * h;
    const double den = 1.0 + h.dot(Ph);
    const Eigen::VectorXd e = W_.transpose() * h - y;
    P_.noalias() -= (Ph * Ph.transpose()) / den;
    W_.noalias() -= (Ph / den) * e.transpose();   // = P_new h e^T
}

void ElmRef::step(const float grf[4], const float *target, bool train, double y_out[16])
{
    double x[4];
    if (cfg_.input_mode == ELM_INPUT_GRF_BINARY) {
        for (int i = 0; i < 4; i++)
            bin_hist_(bin_head_, i) = std::isfinite(grf[i]) ? (double)grf[i] : 0.0;
        bin_head_ = (bin_head_ + 1) % cfg_.binary_window;
        for (int i = 0; i < 4; i++)
            x[i] = bin_hist_.col(i).mean() > cfg_.binary_threshold ? cfg_.binary_high : 0.0;
    } else {
        for (int i = 0; i < 4; i++)
            x[i] = grf[i];
    }
    if (train)
        for (int i = 0; i < 4; i++)
            if (std::isfinite(x[i])) {
                xmin_[i] = std::min(xmin_[i], x[i]);
                xmax_[i] = std::max(xmax_[i], x[i]);
            }
    // Shift the delay vector by one input vector: newest first.
    const int fan_in = 4 * taps_;
    for (int k = fan_in - 1; k >= 4; k--)
        X_(k) = X_(k - 4);
    for (int i = 0; i < 4; i++)
        X_(i) = scale(x[i], xmin_[i], xmax_[i], cfg_.input_lo, cfg_.input_hi);
    hidden(X_, h_);

    const bool st = cfg_.scale_targets != 0;
    if (train && target) {
        bool finite = true;
        for (int o = 0; o < 16; o++)
            finite = finite && std::isfinite(target[o]);
        if (finite) {
            Eigen::VectorXd y(16);
            for (int o = 0; o < 16; o++) {
                if (st) {
                    ymin_[o] = std::min(ymin_[o], (double)target[o]);
                    ymax_[o] = std::max(ymax_[o], (double)target[o]);
                    y(o) = scale(target[o], ymin_[o], ymax_[o], cfg_.target_lo, cfg_.target_hi);
                } else {
                    y(o) = target[o];
                }
            }
            rls_update(h_, y);
        }
    }
    const Eigen::VectorXd ys = W_.transpose() * h_;
    for (int o = 0; o < 16; o++)
        y_out[o] = st ? unscale(ys(o), ymin_[o], ymax_[o], cfg_.target_lo, cfg_.target_hi) : ys(o);
}
