/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 609525d48754f896b4300a1dac5c0064dff8df1506af11f1a689f5093eba24c5 */
#ifndef DCARC_THIRD_ORDER_INTEGRAL__KERNEL_H
#define DCARC_THIRD_ORDER_INTEGRAL__KERNEL_H

/* Internal: the control law, printed by dcarc-gen from CasADi's SX instruction list after
 * common-subexpression elimination (double precision literals and math), for
 * dcarc_third_order_integral.c. Not part of the API: every symbol here is named
 * dcarc_third_order_integral__k_* (two underscores, so that no other controller's names can
 * collide with them). The functions are static inline, defined here: the compiler puts the law
 * into the API function that calls it (no call, no argument copies, no temporaries between the
 * two), and no symbol of them leaves the file that includes this one. */
#include <math.h>

#include "dcarc_third_order_integral.h"

/* How the law's functions are defined: static inline, and with GCC or Clang always inlined
 * unless the build optimises for size (-Os). Define DCARC_THIRD_ORDER_INTEGRAL_NOINLINE to keep
 * them out of line (e.g. to profile the law on its own). */
#if defined(DCARC_THIRD_ORDER_INTEGRAL_NOINLINE) && defined(__GNUC__)
#define DCARC_THIRD_ORDER_INTEGRAL__INLINE static __attribute__((noinline, unused))
#elif defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define DCARC_THIRD_ORDER_INTEGRAL__INLINE static inline __attribute__((always_inline))
#else
#define DCARC_THIRD_ORDER_INTEGRAL__INLINE static inline
#endif

/* u of [33], theta_hat and x_c after one sample from (t, x, x_c, theta_hat, y_d): projection
 * [4], ZOH of [24] (98 CasADi instructions) */
/* control: (t, x[3], xc[1], theta_hat[3], yd[4]) -> (u, theta_next[3], xc_next[1]) */
DCARC_THIRD_ORDER_INTEGRAL__INLINE
void dcarc_third_order_integral__k_control(const dcarc_real *t, const dcarc_real *x,
                                           const dcarc_real *xc, const dcarc_real *theta_hat,
                                           const dcarc_real *yd, dcarc_real *u,
                                           dcarc_real *theta_next, dcarc_real *xc_next)
{
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
    dcarc_real w4;
    dcarc_real w5;
    dcarc_real w6;
    dcarc_real w7;
    /* inputs */
    (void)t;
    /* intermediate terms (62) */
    w0 = yd[2] * theta_hat[0];
    w1 = yd[1] * theta_hat[1];
    w0 = w0 + w1;
    w1 = sin(yd[0]);
    w2 = w1 * theta_hat[2];
    w0 = w0 + w2;
    w0 = yd[3] + w0;
    w2 = x[0] - yd[0];
    w3 = 1175.0 * w2;
    w4 = x[1] - yd[1];
    w5 = 60.0 * w4;
    w3 = w3 + w5;
    w5 = x[2] - yd[2];
    w3 = w3 + w5;
    w6 = 216.38031989373934 * xc[0];
    w3 = w3 + w6;
    w6 = (-1257.3334817248488) * w3;
    w7 = 7500.0 * w2;
    w6 = w6 - w7;
    w7 = 1175.0 * w4;
    w5 = 60.0 * w5;
    w5 = w7 + w5;
    w5 = w6 - w5;
    w6 = 43.28990078143531 * xc[0];
    w7 = 1209.791600944144 * w2;
    w6 = w6 + w7;
    w4 = 176.28123633665587 * w4;
    w4 = w6 + w4;
    w4 = w5 - w4;
    w0 = w0 + w4;
    w4 = fabs(yd[2]);
    w4 = 3.0 * w4;
    w5 = fabs(yd[1]);
    w5 = w5 + w5;
    w4 = w4 + w5;
    w5 = fabs(w1);
    w5 = w5 + w5;
    w4 = w4 + w5;
    w4 = w4 + 0.1;
    w4 = w4 * w4;
    w4 = w4 * w3;
    w4 = 25.0 * w4;
    w0 = w0 - w4;
    w4 = yd[2] * w3;
    w4 = 0.002 * w4;
    w4 = theta_hat[0] - w4;
    w4 = ((w4 >= 1.0) ? w4 : 1.0);
    w4 = ((w4 <= 4.0) ? w4 : 4.0);
    w5 = yd[1] * w3;
    w5 = 0.002 * w5;
    w5 = theta_hat[1] - w5;
    w5 = ((w5 >= 0.0) ? w5 : 0.0);
    w5 = ((w5 <= 2.0) ? w5 : 2.0);
    w1 = w1 * w3;
    w1 = 0.002 * w1;
    w1 = theta_hat[2] - w1;
    w1 = ((w1 >= (-1.0)) ? w1 : (-1.0));
    w1 = ((w1 <= 1.0) ? w1 : 1.0);
    w2 = 0.0034661192864873856 * w2;
    w2 = xc[0] + w2;
    w2 = ((w2 >= (-24.852906958239263)) ? w2 : (-24.852906958239263));
    w2 = ((w2 <= 24.852906958239263) ? w2 : 24.852906958239263);
    /* outputs */
    u[0] = w0;
    theta_next[0] = w4;
    theta_next[1] = w5;
    theta_next[2] = w1;
    xc_next[0] = w2;
}

/* x_c(0) of [27] (18 CasADi instructions) */
/* xc0: (x0[3], yd0[4]) -> (xc0[1]) */
DCARC_THIRD_ORDER_INTEGRAL__INLINE
void dcarc_third_order_integral__k_xc0(const dcarc_real *x0, const dcarc_real *yd0,
                                       dcarc_real *xc0)
{
    dcarc_real w0;
    dcarc_real w1;
    /* inputs */
    /* intermediate terms (8) */
    w0 = x0[0] - yd0[0];
    w0 = 1175.0 * w0;
    w1 = x0[1] - yd0[1];
    w1 = 60.0 * w1;
    w0 = w0 + w1;
    w1 = x0[2] - yd0[2];
    w0 = w0 + w1;
    w0 = (-0.00462149238198318) * w0;
    /* outputs */
    xc0[0] = w0;
}

/* y_d(t) and its derivatives (26 CasADi instructions) */
/* reference: (t) -> (yd[4]) */
DCARC_THIRD_ORDER_INTEGRAL__INLINE
void dcarc_third_order_integral__k_reference(const dcarc_real *t, dcarc_real *yd)
{
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
    dcarc_real w4;
    dcarc_real w5;
    /* inputs */
    /* intermediate terms (16) */
    w0 = sin(t[0]);
    w0 = 0.5 * w0;
    w1 = t[0] + t[0];
    w2 = cos(w1);
    w3 = 0.2 * w2;
    w3 = w0 - w3;
    w4 = cos(t[0]);
    w4 = 0.5 * w4;
    w1 = sin(w1);
    w5 = 0.4 * w1;
    w5 = w4 + w5;
    w2 = 0.8 * w2;
    w0 = w2 - w0;
    w1 = 1.6 * w1;
    w1 = w1 + w4;
    w1 = -w1;
    /* outputs */
    yd[0] = w3;
    yd[1] = w5;
    yd[2] = w0;
    yd[3] = w1;
}

#ifdef DCARC_DIAG

/* as control, with the diagnostic outputs of the law (DCARC_DIAG builds) (132 CasADi
 * instructions) */
/* control_diag: (t, x[3], xc[1], theta_hat[3], yd[4]) -> (u, theta_next[3], xc_next[1], tau[3],
 * xi, x_xi[3], alpha_a, alpha_s1, alpha_s2, k_s1, k_s1_required, h, gain_total, phi_d[3],
 * phi_x[3]) */
DCARC_THIRD_ORDER_INTEGRAL__INLINE
void dcarc_third_order_integral__k_control_diag(const dcarc_real *t, const dcarc_real *x,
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
    dcarc_real w18;
    dcarc_real w19;
    dcarc_real w20;
    dcarc_real w21;
    /* inputs */
    (void)t;
    /* intermediate terms (75) */
    w0 = yd[2] * theta_hat[0];
    w1 = yd[1] * theta_hat[1];
    w0 = w0 + w1;
    w1 = sin(yd[0]);
    w2 = w1 * theta_hat[2];
    w0 = w0 + w2;
    w0 = yd[3] + w0;
    w2 = x[0] - yd[0];
    w3 = 1175.0 * w2;
    w4 = x[1] - yd[1];
    w5 = 60.0 * w4;
    w3 = w3 + w5;
    w5 = x[2] - yd[2];
    w3 = w3 + w5;
    w6 = 216.38031989373934 * xc[0];
    w3 = w3 + w6;
    w6 = (-1257.3334817248488) * w3;
    w7 = 7500.0 * w2;
    w6 = w6 - w7;
    w7 = 1175.0 * w4;
    w5 = 60.0 * w5;
    w5 = w7 + w5;
    w5 = w6 - w5;
    w6 = 43.28990078143531 * xc[0];
    w7 = 1209.791600944144 * w2;
    w6 = w6 + w7;
    w7 = 176.28123633665587 * w4;
    w6 = w6 + w7;
    w5 = w5 - w6;
    w6 = w0 + w5;
    w7 = fabs(yd[2]);
    w7 = 3.0 * w7;
    w8 = fabs(yd[1]);
    w8 = w8 + w8;
    w7 = w7 + w8;
    w8 = fabs(w1);
    w8 = w8 + w8;
    w7 = w7 + w8;
    w7 = w7 + 0.1;
    w8 = w7 * w7;
    w9 = w8 * w3;
    w9 = 25.0 * w9;
    w6 = w6 - w9;
    w10 = yd[2] * w3;
    w11 = 0.002 * w10;
    w11 = theta_hat[0] - w11;
    w11 = ((w11 >= 1.0) ? w11 : 1.0);
    w11 = ((w11 <= 4.0) ? w11 : 4.0);
    w12 = yd[1] * w3;
    w13 = 0.002 * w12;
    w13 = theta_hat[1] - w13;
    w13 = ((w13 >= 0.0) ? w13 : 0.0);
    w13 = ((w13 <= 2.0) ? w13 : 2.0);
    w14 = w1 * w3;
    w15 = 0.002 * w14;
    w15 = theta_hat[2] - w15;
    w15 = ((w15 >= (-1.0)) ? w15 : (-1.0));
    w15 = ((w15 <= 1.0) ? w15 : 1.0);
    w16 = 0.0034661192864873856 * w2;
    w16 = xc[0] + w16;
    w16 = ((w16 >= (-24.852906958239263)) ? w16 : (-24.852906958239263));
    w16 = ((w16 <= 24.852906958239263) ? w16 : 24.852906958239263);
    w10 = -w10;
    w12 = -w12;
    w14 = -w14;
    w9 = -w9;
    w8 = 25.0 * w8;
    w8 = 1257.3334817248488 + w8;
    w17 = -yd[2];
    w18 = -yd[1];
    w1 = -w1;
    w19 = -x[2];
    w20 = -x[1];
    w21 = sin(x[0]);
    w21 = -w21;
    /* outputs */
    u[0] = w6;
    theta_next[0] = w11;
    theta_next[1] = w13;
    theta_next[2] = w15;
    xc_next[0] = w16;
    tau[0] = w10;
    tau[1] = w12;
    tau[2] = w14;
    xi[0] = w3;
    x_xi[0] = xc[0];
    x_xi[1] = w2;
    x_xi[2] = w4;
    alpha_a[0] = w0;
    alpha_s1[0] = w5;
    alpha_s2[0] = w9;
    k_s1[0] = 1257.3334817248488;
    k_s1_required[0] = 1257.3334817248488;
    h[0] = w7;
    gain_total[0] = w8;
    phi_d[0] = w17;
    phi_d[1] = w18;
    phi_d[2] = w1;
    phi_x[0] = w19;
    phi_x[1] = w20;
    phi_x[2] = w21;
}
#endif

#endif /* DCARC_THIRD_ORDER_INTEGRAL__KERNEL_H */
