/*
 * mem_layout.c - the controller's RAM, part by part, as the target compiler
 * lays it out.  Never linked: each SIZE() below becomes a symbol whose size is
 * the sizeof() of one part, and size_report.py reads those sizes with
 * `arm-none-eabi-nm -S`, so the figures in build/firmware-arm.json and
 * docs/embedded.md are measured, not computed by hand.
 */
#include "controller.h"

#define MEMBER_SIZE(type, member) sizeof(((type *)0)->member)

/* The controller state fits an STM32F405's 64 KiB core-coupled RAM at the
 * paper's N = M = 80 (the shipped int8 form of W_in; docs/embedded.md). */
#define CCM_BYTES 65536
#if !defined(ELM_W_IN_FLOAT) && ELM_MAX_HIDDEN == 80 && ELM_MAX_TAPS == 80
_Static_assert(sizeof(hyq_ctrl_t) <= CCM_BYTES, "hyq_ctrl_t no longer fits the 64 KiB CCM");
#endif
#define SIZE(name, bytes) __attribute__((used)) const unsigned char hyq_mem_##name[bytes] = { 0 };

SIZE(ctrl_total, sizeof(hyq_ctrl_t))
SIZE(ctrl_cfg, MEMBER_SIZE(hyq_ctrl_t, cfg))
SIZE(ctrl_trot, MEMBER_SIZE(hyq_ctrl_t, trot))
SIZE(ctrl_trunk, MEMBER_SIZE(hyq_ctrl_t, trunk))
SIZE(ctrl_rse, MEMBER_SIZE(hyq_ctrl_t, rse))
SIZE(ctrl_delay, MEMBER_SIZE(hyq_ctrl_t, delay))
SIZE(ctrl_link, MEMBER_SIZE(hyq_ctrl_t, link))
SIZE(ctrl_nrmse_win, MEMBER_SIZE(hyq_ctrl_t, nrmse_win))
SIZE(ctrl_tel, MEMBER_SIZE(hyq_ctrl_t, tel))
SIZE(elm_total, sizeof(elm_t))
SIZE(elm_w_in, MEMBER_SIZE(elm_t, w_in))
#ifndef ELM_W_IN_FLOAT
SIZE(elm_w_in_qsum, MEMBER_SIZE(elm_t, w_in_qsum))
#endif
SIZE(elm_b_hidden, MEMBER_SIZE(elm_t, b_hidden))
SIZE(elm_h, MEMBER_SIZE(elm_t, h))
SIZE(elm_buffer, MEMBER_SIZE(elm_t, buffer))
SIZE(elm_x_scaler, MEMBER_SIZE(elm_t, x_scaler))
SIZE(elm_y_scaler, MEMBER_SIZE(elm_t, y_scaler))
SIZE(elm_binarizer, MEMBER_SIZE(elm_t, binarizer))
SIZE(rls_total, sizeof(rls_t))
SIZE(rls_u, MEMBER_SIZE(rls_t, u))
SIZE(rls_d, MEMBER_SIZE(rls_t, d))
SIZE(rls_w, MEMBER_SIZE(rls_t, w))
SIZE(rls_gain, MEMBER_SIZE(rls_t, gain))
SIZE(rls_err, MEMBER_SIZE(rls_t, err))

/* The compile-time maxima the sizes belong to. */
SIZE(param_max_taps_M, ELM_MAX_TAPS)
SIZE(param_max_hidden_N, ELM_MAX_HIDDEN)
SIZE(param_hidden_pad, ELM_HIDDEN_PAD)
