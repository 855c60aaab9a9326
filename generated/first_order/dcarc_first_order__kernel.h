/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 48fe2912d379d3268750ef61d8c5617ac198ae6d86456e365bbdb351bf19c80b */
#ifndef DCARC_FIRST_ORDER__KERNEL_H
#define DCARC_FIRST_ORDER__KERNEL_H

/* Internal: the control law, printed by dcarc-gen from CasADi's SX instruction list after
 * common-subexpression elimination (double precision literals and math), for
 * dcarc_first_order.c. Not part of the API: every symbol here is named dcarc_first_order__k_*
 * (two underscores, so that no other controller's names can collide with them). The functions
 * are static inline, defined here: the compiler puts the law into the API function that calls
 * it (no call, no argument copies, no temporaries between the two), and no symbol of them
 * leaves the file that includes this one. */
#include <math.h>

#include "dcarc_first_order.h"

/* How the law's functions are defined: static inline, and with GCC or Clang always inlined
 * unless the build optimises for size (-Os). Define DCARC_FIRST_ORDER_NOINLINE to keep them out
 * of line (e.g. to profile the law on its own). */
#if defined(DCARC_FIRST_ORDER_NOINLINE) && defined(__GNUC__)
#define DCARC_FIRST_ORDER__INLINE static __attribute__((noinline, unused))
#elif defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define DCARC_FIRST_ORDER__INLINE static inline __attribute__((always_inline))
#else
#define DCARC_FIRST_ORDER__INLINE static inline
#endif

/* u of [33], theta_hat and x_c after one sample from (t, x, x_c, theta_hat, y_d): projection
 * [4], ZOH of [24] (59 CasADi instructions) */
/* control: (t, x[1], xc[0], theta_hat[3], yd[2]) -> (u, theta_next[3], xc_next[0]) */
DCARC_FIRST_ORDER__INLINE
void dcarc_first_order__k_control(const dcarc_real *t, const dcarc_real *x, const dcarc_real *xc,
                                  const dcarc_real *theta_hat, const dcarc_real *yd,
                                  dcarc_real *u, dcarc_real *theta_next, dcarc_real *xc_next)
{
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
    dcarc_real w4;
    /* inputs */
    (void)t;
    (void)xc;
    /* intermediate terms (38) */
    w0 = yd[0] * theta_hat[0];
    w1 = fabs(yd[0]);
    w2 = yd[0] * w1;
    w3 = w2 * theta_hat[1];
    w0 = w0 + w3;
    w0 = w0 + theta_hat[2];
    w0 = yd[1] + w0;
    w3 = x[0] - yd[0];
    w4 = (-23.0) * w3;
    w0 = w0 + w4;
    w1 = 0.8 * w1;
    w4 = fabs(w2);
    w4 = 0.5 * w4;
    w1 = w1 + w4;
    w1 = w1 + 1.0;
    w4 = fabs(x[0]);
    w4 = 0.02 * w4;
    w4 = 0.05 + w4;
    w1 = w1 + w4;
    w4 = 55.7 * w1;
    w4 = w4 * w3;
    w4 = tanh(w4);
    w1 = w1 * w4;
    w0 = w0 - w1;
    w1 = yd[0] * w3;
    w1 = 0.1 * w1;
    w1 = theta_hat[0] - w1;
    w1 = ((w1 >= 0.2) ? w1 : 0.2);
    w1 = ((w1 <= 1.0) ? w1 : 1.0);
    w2 = w2 * w3;
    w2 = 0.1 * w2;
    w2 = theta_hat[1] - w2;
    w2 = ((w2 >= 0.0) ? w2 : 0.0);
    w2 = ((w2 <= 0.5) ? w2 : 0.5);
    w3 = 0.1 * w3;
    w3 = theta_hat[2] - w3;
    w3 = ((w3 >= (-0.5)) ? w3 : (-0.5));
    w3 = ((w3 <= 0.5) ? w3 : 0.5);
    /* outputs */
    u[0] = w0;
    theta_next[0] = w1;
    theta_next[1] = w2;
    theta_next[2] = w3;
    (void)xc_next;
}

/* x_c(0) of [27] (0 CasADi instructions) */
/* xc0: (x0[1], yd0[2]) -> (xc0[0]) */
DCARC_FIRST_ORDER__INLINE
void dcarc_first_order__k_xc0(const dcarc_real *x0, const dcarc_real *yd0, dcarc_real *xc0)
{
    /* inputs */
    (void)x0;
    (void)yd0;
    /* intermediate terms (0) */
    /* outputs */
    (void)xc0;
}

/* y_d(t) and its derivatives (22 CasADi instructions) */
/* reference: (t) -> (yd[2]) */
DCARC_FIRST_ORDER__INLINE
void dcarc_first_order__k_reference(const dcarc_real *t, dcarc_real *yd)
{
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
    /* inputs */
    /* intermediate terms (13) */
    w0 = t[0] + t[0];
    w1 = sin(w0);
    w1 = 0.4 * w1;
    w1 = 1.0 + w1;
    w2 = 5.3 * t[0];
    w3 = sin(w2);
    w3 = 0.3 * w3;
    w1 = w1 + w3;
    w0 = cos(w0);
    w0 = 0.8 * w0;
    w2 = cos(w2);
    w2 = 1.5899999999999999 * w2;
    w0 = w0 + w2;
    /* outputs */
    yd[0] = w1;
    yd[1] = w0;
}

#ifdef DCARC_DIAG

/* as control, with the diagnostic outputs of the law (DCARC_DIAG builds) (90 CasADi
 * instructions) */
/* control_diag: (t, x[1], xc[0], theta_hat[3], yd[2]) -> (u, theta_next[3], xc_next[0], tau[3],
 * xi, alpha_a, alpha_s1, alpha_s2, k_s1, k_s1_required, h, gain_total, phi_d[3], phi_x[3]) */
DCARC_FIRST_ORDER__INLINE
void dcarc_first_order__k_control_diag(const dcarc_real *t, const dcarc_real *x,
                                       const dcarc_real *xc, const dcarc_real *theta_hat,
                                       const dcarc_real *yd, dcarc_real *u,
                                       dcarc_real *theta_next, dcarc_real *xc_next,
                                       dcarc_real *tau, dcarc_real *xi, dcarc_real *alpha_a,
                                       dcarc_real *alpha_s1, dcarc_real *alpha_s2,
                                       dcarc_real *k_s1, dcarc_real *k_s1_required, dcarc_real *h,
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
    /* inputs */
    (void)t;
    (void)xc;
    /* intermediate terms (50) */
    w0 = yd[0] * theta_hat[0];
    w1 = fabs(yd[0]);
    w2 = yd[0] * w1;
    w3 = w2 * theta_hat[1];
    w0 = w0 + w3;
    w0 = w0 + theta_hat[2];
    w0 = yd[1] + w0;
    w3 = x[0] - yd[0];
    w4 = (-23.0) * w3;
    w5 = w0 + w4;
    w1 = 0.8 * w1;
    w6 = fabs(w2);
    w6 = 0.5 * w6;
    w1 = w1 + w6;
    w1 = w1 + 1.0;
    w6 = fabs(x[0]);
    w7 = 0.02 * w6;
    w7 = 0.05 + w7;
    w1 = w1 + w7;
    w7 = 55.7 * w1;
    w7 = w7 * w3;
    w7 = tanh(w7);
    w7 = w1 * w7;
    w5 = w5 - w7;
    w8 = yd[0] * w3;
    w9 = 0.1 * w8;
    w9 = theta_hat[0] - w9;
    w9 = ((w9 >= 0.2) ? w9 : 0.2);
    w9 = ((w9 <= 1.0) ? w9 : 1.0);
    w10 = w2 * w3;
    w11 = 0.1 * w10;
    w11 = theta_hat[1] - w11;
    w11 = ((w11 >= 0.0) ? w11 : 0.0);
    w11 = ((w11 <= 0.5) ? w11 : 0.5);
    w12 = 0.1 * w3;
    w12 = theta_hat[2] - w12;
    w12 = ((w12 >= (-0.5)) ? w12 : (-0.5));
    w12 = ((w12 <= 0.5) ? w12 : 0.5);
    w8 = -w8;
    w10 = -w10;
    w13 = -w3;
    w7 = -w7;
    w14 = w1 * w1;
    w14 = 55.7 * w14;
    w14 = 23.0 + w14;
    w15 = -yd[0];
    w2 = -w2;
    w16 = -x[0];
    w6 = x[0] * w6;
    w6 = -w6;
    /* outputs */
    u[0] = w5;
    theta_next[0] = w9;
    theta_next[1] = w11;
    theta_next[2] = w12;
    (void)xc_next;
    tau[0] = w8;
    tau[1] = w10;
    tau[2] = w13;
    xi[0] = w3;
    alpha_a[0] = w0;
    alpha_s1[0] = w4;
    alpha_s2[0] = w7;
    k_s1[0] = 23.0;
    k_s1_required[0] = 23.0;
    h[0] = w1;
    gain_total[0] = w14;
    phi_d[0] = w15;
    phi_d[1] = w2;
    phi_d[2] = -1.0;
    phi_x[0] = w16;
    phi_x[1] = w6;
    phi_x[2] = -1.0;
}
#endif

#endif /* DCARC_FIRST_ORDER__KERNEL_H */
