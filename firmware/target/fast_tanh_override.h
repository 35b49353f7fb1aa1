/*
 * fast_tanh_override.h - force-included (gcc -include) into the firmware's
 * objects when built with HYQ_FAST_TANH: every tanhf() call becomes
 * hyq_fast_tanhf().  <math.h> first, so the source's own #include of it is a
 * no-op and does not redeclare tanhf under the macro.
 */
#ifndef HYQ_FAST_TANH_OVERRIDE_H
#define HYQ_FAST_TANH_OVERRIDE_H

#include <math.h>
#include "fast_tanh.h"

#define tanhf(x) hyq_fast_tanhf(x)

#endif
