/* Shared declarations of the hand-written benchmark laws (hand_*.c): the real type
 * (double, or float with -DHM_SINGLE and the float maths of C99), the state and the step.
 * The design constants come from the tool's report, passed as -D flags by
 * benchmarks/run.py (the numbers anyone would copy from `dcarc-gen check`). */
#ifndef HAND_LAW_H
#define HAND_LAW_H
#include <math.h>

#ifndef HM_NP
#error "compile with the design constants (see benchmarks/run.py)"
#endif

#ifdef HM_SINGLE
typedef float hm_real;
#define HM_SIN sinf
#define HM_COS cosf
#define HM_EXP expf
#define HM_TANH tanhf
#define HM_ATAN atanf
#define HM_ABS fabsf
#else
typedef double hm_real;
#define HM_SIN sin
#define HM_COS cos
#define HM_EXP exp
#define HM_TANH tanh
#define HM_ATAN atan
#define HM_ABS fabs
#endif
#define HM_R(v) ((hm_real)(v))

typedef struct { hm_real theta_hat[HM_NP]; } hm_state;

/* u of the DCARC law [33] at (x, yd); theta_hat advanced by the projection [4]
 * (clamped by plain comparisons); no input or output checks */
hm_real hm_step(hm_state *s, const hm_real x[2], const hm_real yd[3]);

#endif
