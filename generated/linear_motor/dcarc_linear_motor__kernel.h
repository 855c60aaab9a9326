/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 50a4d039eda8dd8ed74c6f69fff78ad2fab1d718d003552502ab84b7592aa7f8 */
#ifndef DCARC_LINEAR_MOTOR__KERNEL_H
#define DCARC_LINEAR_MOTOR__KERNEL_H

/* Internal: the control law, printed by dcarc-gen from CasADi's SX instruction list after
 * common-subexpression elimination (double precision literals and math), for
 * dcarc_linear_motor.c. Not part of the API: every symbol here is named dcarc_linear_motor__k_*
 * (two underscores, so that no other controller's names can collide with them). The functions
 * are static inline, defined here: the compiler puts the law into the API function that calls
 * it (no call, no argument copies, no temporaries between the two), and no symbol of them
 * leaves the file that includes this one. */
#include <math.h>

#include "dcarc_linear_motor.h"

/* How the law's functions are defined: static inline, and with GCC or Clang always inlined
 * unless the build optimises for size (-Os). Define DCARC_LINEAR_MOTOR_NOINLINE to keep them
 * out of line (e.g. to profile the law on its own). */
#if defined(DCARC_LINEAR_MOTOR_NOINLINE) && defined(__GNUC__)
#define DCARC_LINEAR_MOTOR__INLINE static __attribute__((noinline, unused))
#elif defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define DCARC_LINEAR_MOTOR__INLINE static inline __attribute__((always_inline))
#else
#define DCARC_LINEAR_MOTOR__INLINE static inline
#endif

/* u of [33], theta_hat and x_c after one sample from (t, x, x_c, theta_hat, y_d): projection
 * [4], ZOH of [24] (67 CasADi instructions) */
/* control: (t, x[2], xc[0], theta_hat[3], yd[3]) -> (u, theta_next[3], xc_next[0]) */
DCARC_LINEAR_MOTOR__INLINE
void dcarc_linear_motor__k_control(const dcarc_real *t, const dcarc_real *x, const dcarc_real *xc,
                                   const dcarc_real *theta_hat, const dcarc_real *yd,
                                   dcarc_real *u, dcarc_real *theta_next, dcarc_real *xc_next)
{
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
    dcarc_real w4;
    dcarc_real w5;
    /* inputs */
    (void)t;
    (void)xc;
    /* intermediate terms (42) */
    w0 = yd[1] * theta_hat[0];
    w1 = yd[1] + yd[1];
    w1 = tanh(w1);
    w2 = w1 * theta_hat[1];
    w0 = w0 + w2;
    w0 = w0 + theta_hat[2];
    w0 = yd[2] + w0;
    w2 = x[0] - yd[0];
    w3 = 40.0 * w2;
    w4 = x[1] - yd[1];
    w3 = w3 + w4;
    w5 = (-61.88854381999832) * w3;
    w4 = 40.0 * w4;
    w4 = w5 - w4;
    w2 = 17.888543819998322 * w2;
    w2 = w4 - w2;
    w0 = w0 + w2;
    w2 = fabs(yd[1]);
    w2 = 1.5 * w2;
    w4 = fabs(w1);
    w4 = 0.9 * w4;
    w2 = w2 + w4;
    w2 = w2 + 2.0;
    w2 = w2 + 0.2;
    w2 = w2 * w2;
    w2 = w2 * w3;
    w2 = 25.0 * w2;
    w0 = w0 - w2;
    w2 = yd[1] * w3;
    w2 = 0.05 * w2;
    w2 = theta_hat[0] - w2;
    w2 = ((w2 >= 0.5) ? w2 : 0.5);
    w2 = ((w2 <= 2.0) ? w2 : 2.0);
    w1 = w1 * w3;
    w1 = 0.05 * w1;
    w1 = theta_hat[1] - w1;
    w1 = ((w1 >= 0.1) ? w1 : 0.1);
    w1 = ((w1 <= 1.0) ? w1 : 1.0);
    w3 = 0.2 * w3;
    w3 = theta_hat[2] - w3;
    w3 = ((w3 >= (-1.0)) ? w3 : (-1.0));
    w3 = ((w3 <= 1.0) ? w3 : 1.0);
    /* outputs */
    u[0] = w0;
    theta_next[0] = w2;
    theta_next[1] = w1;
    theta_next[2] = w3;
    (void)xc_next;
}

/* x_c(0) of [27] (0 CasADi instructions) */
/* xc0: (x0[2], yd0[3]) -> (xc0[0]) */
DCARC_LINEAR_MOTOR__INLINE
void dcarc_linear_motor__k_xc0(const dcarc_real *x0, const dcarc_real *yd0, dcarc_real *xc0)
{
    /* inputs */
    (void)x0;
    (void)yd0;
    /* intermediate terms (0) */
    /* outputs */
    (void)xc0;
}

/* y_d(t) and its derivatives (38 CasADi instructions) */
/* reference: (t) -> (yd[3]) */
DCARC_LINEAR_MOTOR__INLINE
void dcarc_linear_motor__k_reference(const dcarc_real *t, dcarc_real *yd)
{
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
    dcarc_real w4;
    dcarc_real w5;
    dcarc_real w6;
    dcarc_real w7;
    dcarc_real w8;
    dcarc_real w9;
    /* inputs */
    /* intermediate terms (27) */
    w0 = 3.141592653589793 * t[0];
    w1 = sin(w0);
    w2 = 0.1 * w1;
    w3 = t[0] * t[0];
    w3 = (-4.0) * w3;
    w3 = exp(w3);
    w4 = 1.0 - w3;
    w5 = w2 * w4;
    w0 = cos(w0);
    w0 = 0.3141592653589793 * w0;
    w6 = w4 * w0;
    w7 = (-8.0) * t[0];
    w8 = w3 * w7;
    w9 = w2 * w8;
    w6 = w6 - w9;
    w9 = w0 * w8;
    w1 = 0.9869604401089358 * w1;
    w1 = w4 * w1;
    w1 = w9 + w1;
    w0 = w8 * w0;
    w4 = w7 * w8;
    w3 = (-8.0) * w3;
    w3 = w4 + w3;
    w2 = w2 * w3;
    w0 = w0 + w2;
    w0 = w1 + w0;
    w0 = -w0;
    /* outputs */
    yd[0] = w5;
    yd[1] = w6;
    yd[2] = w0;
}

#ifdef DCARC_DIAG

/* as control, with the diagnostic outputs of the law (DCARC_DIAG builds) (98 CasADi
 * instructions) */
/* control_diag: (t, x[2], xc[0], theta_hat[3], yd[3]) -> (u, theta_next[3], xc_next[0], tau[3],
 * xi, x_xi, alpha_a, alpha_s1, alpha_s2, k_s1, k_s1_required, h, gain_total, phi_d[3],
 * phi_x[3]) */
DCARC_LINEAR_MOTOR__INLINE
void dcarc_linear_motor__k_control_diag(const dcarc_real *t, const dcarc_real *x,
                                        const dcarc_real *xc, const dcarc_real *theta_hat,
                                        const dcarc_real *yd, dcarc_real *u,
                                        dcarc_real *theta_next, dcarc_real *xc_next,
                                        dcarc_real *tau, dcarc_real *xi, dcarc_real *x_xi,
                                        dcarc_real *alpha_a, dcarc_real *alpha_s1,
                                        dcarc_real *alpha_s2, dcarc_real *k_s1,
                                        dcarc_real *k_s1_required, dcarc_real *h,
                                        dcarc_real *gain_total, dcarc_real *phi_d,
                                        dcarc_real *phi_x)
{
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
    dcarc_real w4;
    dcarc_real w5;
    dcarc_real w6;
    dcarc_real w7;
    dcarc_real w8;
    dcarc_real w9;
    dcarc_real w10;
    dcarc_real w11;
    dcarc_real w12;
    dcarc_real w13;
    dcarc_real w14;
    dcarc_real w15;
    dcarc_real w16;
    dcarc_real w17;
    /* inputs */
    (void)t;
    (void)xc;
    /* intermediate terms (54) */
    w0 = yd[1] * theta_hat[0];
    w1 = yd[1] + yd[1];
    w1 = tanh(w1);
    w2 = w1 * theta_hat[1];
    w0 = w0 + w2;
    w0 = w0 + theta_hat[2];
    w0 = yd[2] + w0;
    w2 = x[0] - yd[0];
    w3 = 40.0 * w2;
    w4 = x[1] - yd[1];
    w3 = w3 + w4;
    w5 = (-61.88854381999832) * w3;
    w4 = 40.0 * w4;
    w4 = w5 - w4;
    w5 = 17.888543819998322 * w2;
    w4 = w4 - w5;
    w5 = w0 + w4;
    w6 = fabs(yd[1]);
    w6 = 1.5 * w6;
    w7 = fabs(w1);
    w7 = 0.9 * w7;
    w6 = w6 + w7;
    w6 = w6 + 2.0;
    w6 = w6 + 0.2;
    w7 = w6 * w6;
    w8 = w7 * w3;
    w8 = 25.0 * w8;
    w5 = w5 - w8;
    w9 = yd[1] * w3;
    w10 = 0.05 * w9;
    w10 = theta_hat[0] - w10;
    w10 = ((w10 >= 0.5) ? w10 : 0.5);
    w10 = ((w10 <= 2.0) ? w10 : 2.0);
    w11 = w1 * w3;
    w12 = 0.05 * w11;
    w12 = theta_hat[1] - w12;
    w12 = ((w12 >= 0.1) ? w12 : 0.1);
    w12 = ((w12 <= 1.0) ? w12 : 1.0);
    w13 = 0.2 * w3;
    w13 = theta_hat[2] - w13;
    w13 = ((w13 >= (-1.0)) ? w13 : (-1.0));
    w13 = ((w13 <= 1.0) ? w13 : 1.0);
    w9 = -w9;
    w11 = -w11;
    w14 = -w3;
    w8 = -w8;
    w7 = 25.0 * w7;
    w7 = 61.88854381999832 + w7;
    w15 = -yd[1];
    w1 = -w1;
    w16 = -x[1];
    w17 = x[1] + x[1];
    w17 = tanh(w17);
    w17 = -w17;
    /* outputs */
    u[0] = w5;
    theta_next[0] = w10;
    theta_next[1] = w12;
    theta_next[2] = w13;
    (void)xc_next;
    tau[0] = w9;
    tau[1] = w11;
    tau[2] = w14;
    xi[0] = w3;
    x_xi[0] = w2;
    alpha_a[0] = w0;
    alpha_s1[0] = w4;
    alpha_s2[0] = w8;
    k_s1[0] = 61.88854381999832;
    k_s1_required[0] = 61.88854381999832;
    h[0] = w6;
    gain_total[0] = w7;
    phi_d[0] = w15;
    phi_d[1] = w1;
    phi_d[2] = -1.0;
    phi_x[0] = w16;
    phi_x[1] = w17;
    phi_x[2] = -1.0;
}
#endif

#endif /* DCARC_LINEAR_MOTOR__KERNEL_H */
