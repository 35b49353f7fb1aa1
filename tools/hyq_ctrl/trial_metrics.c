#include "trial_metrics.h"

#include <math.h>
#include <string.h>

#include "leg_kinematics.h"

void metrics_init(trial_metrics_t *m, double dt, double target_freq_hz, double freq_t0, double freq_t1,
                  double drift_t0, double drift_t1)
{
    memset(m, 0, sizeof(*m));
    m->dt = dt;
    m->target_freq_hz = target_freq_hz;
    m->y_lo = m->y_lo_all = INFINITY;
    m->y_hi_all = -INFINITY;
    m->y_hi = -INFINITY;
    m->freq_t0 = freq_t0;
    m->freq_t1 = freq_t1;
    m->drift_t0 = drift_t0;
    m->drift_t1 = drift_t1;
    m->win_len = (uint32_t)lround(1.0 / (target_freq_hz * dt));
    m->fall_time_s = NAN;
    safety_params_t sp; /* one fall criterion: the firmware's */
    safety_params_default(&sp);
    m->fall_min_height = sp.fall_min_height;
    m->fall_max_tilt = sp.fall_max_tilt;
}

static void track_contacts(trial_metrics_t *m, double t, const float grf[HYQ_NUM_LEGS])
{
    const double min_gap = 0.5 / m->target_freq_hz; /* debounce: half a period */
    const int in_window = t >= m->freq_t0 && t < m->freq_t1;
    m->window_ticks += (uint64_t)in_window;
    for (int i = 0; i < HYQ_NUM_LEGS; i++) {
        m->unloaded_ticks[i] += (uint64_t)(in_window && grf[i] < CONTACT_OFF_N);
        if (!m->contact[i] && grf[i] > CONTACT_ON_N) {
            m->contact[i] = 1;
            if (in_window &&
                (m->onsets[i] == 0 || t - m->last_onset[i] > min_gap)) {
                if (m->onsets[i] == 0)
                    m->first_onset[i] = t;
                m->last_onset[i] = t;
                m->onsets[i]++;
            }
        } else if (m->contact[i] && grf[i] < CONTACT_OFF_N) {
            m->contact[i] = 0;
        }
    }
}

static double wrap_pi(double a)
{
    while (a > M_PI)
        a -= 2.0 * M_PI;
    while (a <= -M_PI)
        a += 2.0 * M_PI;
    return a;
}

static void track_phase(trial_metrics_t *m, double t, const hyq_ctrl_telemetry_t *tel)
{
    const double w = 2.0 * M_PI * m->target_freq_hz;
    for (int foot = 0; foot < 2; foot++) { /* LF, RF */
        float q_pred[3], p_pred[3], p_tgt[3];
        q_pred[0] = tel->q_target[HYQ_JIDX(foot, HYQ_HAA)];
        q_pred[1] = tel->y_pred[2 * foot + 0];
        q_pred[2] = tel->y_pred[2 * foot + 1];
        leg_fk(foot, q_pred, p_pred);
        leg_fk(foot, &tel->q_target[HYQ_JIDX(foot, 0)], p_tgt);
        m->acc_pred[foot][0] += p_pred[2] * cos(w * t);
        m->acc_pred[foot][1] -= p_pred[2] * sin(w * t);
        m->acc_tgt[foot][0] += p_tgt[2] * cos(w * t);
        m->acc_tgt[foot][1] -= p_tgt[2] * sin(w * t);
    }
    if (++m->win_n < m->win_len)
        return;
    for (int foot = 0; foot < 2; foot++) {
        double d = atan2(m->acc_pred[foot][1], m->acc_pred[foot][0]) -
                   atan2(m->acc_tgt[foot][1], m->acc_tgt[foot][0]);
        d = wrap_pi(d);
        if (m->windows == 0) {
            m->phase_first[foot] = d;
            m->phase_last[foot] = d;
        } else { /* unwrap against the previous window */
            m->phase_last[foot] += wrap_pi(d - wrap_pi(m->phase_last[foot]));
        }
    }
    m->windows++;
    m->win_n = 0;
    memset(m->acc_pred, 0, sizeof(m->acc_pred));
    memset(m->acc_tgt, 0, sizeof(m->acc_tgt));
}

int metrics_tick(trial_metrics_t *m, double t, const hyq_ctrl_telemetry_t *tel, int net_ran,
                 const float grf[HYQ_NUM_LEGS], const double trunk_pos[3], const double trunk_rpy[3])
{
    if (net_ran) {
        double sq = 0.0;
        for (int i = 0; i < ELM_NUM_OUTPUTS; i++) {
            const double e = (double)tel->y_pred[i] - (double)tel->y_target[i];
            sq += e * e;
            if (tel->phase == PHASE_TRAINING) {
                m->y_lo = fmin(m->y_lo, tel->y_target[i]);
                m->y_hi = fmax(m->y_hi, tel->y_target[i]);
            }
            m->y_lo_all = fmin(m->y_lo_all, tel->y_target[i]);
            m->y_hi_all = fmax(m->y_hi_all, tel->y_target[i]);
        }
        if (tel->phase < 3) {
            m->sq[tel->phase] += sq;
            m->n[tel->phase] += ELM_NUM_OUTPUTS;
        }
        if (t >= m->drift_t0 && t < m->drift_t1)
            track_phase(m, t, tel);
    }
    track_contacts(m, t, grf);
    if (!m->fell && (trunk_pos[2] < m->fall_min_height || fabs(trunk_rpy[0]) > m->fall_max_tilt ||
                     fabs(trunk_rpy[1]) > m->fall_max_tilt)) {
        m->fell = 1;
        m->fall_time_s = t;
        return 1;
    }
    return 0;
}

double metrics_nrmse(const trial_metrics_t *m, int phase)
{
    /* Normalised by the target range of training; a trial without training
     * (--train=0) falls back to the target range of the whole trial. */
    const double range = m->y_hi > m->y_lo ? m->y_hi - m->y_lo : m->y_hi_all - m->y_lo_all;
    if (phase < 0 || phase > 2 || m->n[phase] == 0 || !(range > 0.0))
        return NAN;
    return sqrt(m->sq[phase] / (double)m->n[phase]) / range;
}

double metrics_freq_hz(const trial_metrics_t *m)
{
    double sum = 0.0;
    int feet = 0;
    for (int i = 0; i < HYQ_NUM_LEGS; i++) {
        if (m->onsets[i] >= 3 && m->last_onset[i] > m->first_onset[i]) {
            sum += (m->onsets[i] - 1) / (m->last_onset[i] - m->first_onset[i]);
            feet++;
        }
    }
    return feet ? sum / feet : NAN;
}

double metrics_phase_drift_rad(const trial_metrics_t *m)
{
    if (m->windows < 2)
        return NAN;
    /* Change of (predicted - target) phase from the first to the last gait
     * period; negative: the prediction falls behind the target (hyqtools.hyq_metrics
     * uses the same convention). */
    return 0.5 * ((m->phase_last[0] - m->phase_first[0]) + (m->phase_last[1] - m->phase_first[1]));
}

double metrics_swing_fraction(const trial_metrics_t *m)
{
    if (m->window_ticks == 0)
        return NAN;
    double sum = 0.0;
    for (int i = 0; i < HYQ_NUM_LEGS; i++)
        sum += (double)m->unloaded_ticks[i];
    return sum / (HYQ_NUM_LEGS * (double)m->window_ticks);
}
