/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 f7c5c17915860109733bcdbced93dd5e0c31b20b0b50000b067667ff43074891 */
#ifndef DCARC_PENDULUM_ACTUATOR__KERNEL_H
#define DCARC_PENDULUM_ACTUATOR__KERNEL_H

/* Internal: the control law, printed by dcarc-gen from CasADi's SX instruction list after
 * common-subexpression elimination (double precision literals and math), for
 * dcarc_pendulum_actuator.c. Not part of the API: every symbol here is named
 * dcarc_pendulum_actuator__k_* (two underscores, so that no other controller's names can
 * collide with them). The functions are static inline, defined here: the compiler puts the law
 * into the API function that calls it (no call, no argument copies, no temporaries between the
 * two), and no symbol of them leaves the file that includes this one. */
#include <math.h>

#include "dcarc_pendulum_actuator.h"

/* How the law's functions are defined: static inline, and with GCC or Clang always inlined
 * unless the build optimises for size (-Os). Define DCARC_PENDULUM_ACTUATOR_NOINLINE to keep
 * them out of line (e.g. to profile the law on its own). */
#if defined(DCARC_PENDULUM_ACTUATOR_NOINLINE) && defined(__GNUC__)
#define DCARC_PENDULUM_ACTUATOR__INLINE static __attribute__((noinline, unused))
#elif defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define DCARC_PENDULUM_ACTUATOR__INLINE static inline __attribute__((always_inline))
#else
#define DCARC_PENDULUM_ACTUATOR__INLINE static inline
#endif

/* v of [46] (backstepping), theta_hat and x_c after one sample from (t, x, x_c, theta_hat,
 * y_d): projection [4], ZOH of [24] (165 CasADi instructions) */
/* control: (t, x[3], xc[0], theta_hat[4], yd[4]) -> (u, theta_next[4], xc_next[0]) */
DCARC_PENDULUM_ACTUATOR__INLINE
void dcarc_pendulum_actuator__k_control(const dcarc_real *t, const dcarc_real *x,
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
    dcarc_real w8;
    dcarc_real w9;
    dcarc_real w10;
    dcarc_real w11;
    dcarc_real w12;
    dcarc_real w13;
    dcarc_real w14;
    dcarc_real w15;
    /* inputs */
    (void)t;
    (void)xc;
    /* intermediate terms (124) */
    w0 = cos(yd[0]);
    w1 = w0 * theta_hat[0];
    w1 = w1 * yd[1];
    w2 = theta_hat[1] * yd[2];
    w1 = w1 + w2;
    w1 = w1 + yd[3];
    w2 = sin(yd[0]);
    w3 = w2 * theta_hat[0];
    w4 = yd[1] * theta_hat[1];
    w3 = w3 + w4;
    w3 = yd[2] + w3;
    w4 = w3 * theta_hat[2];
    w4 = theta_hat[3] - w4;
    w1 = w1 - w4;
    w4 = x[0] - yd[0];
    w5 = 20.0 * w4;
    w6 = x[1] - yd[1];
    w7 = w5 + w6;
    w8 = (-20.708333333333332) * w7;
    w6 = 20.0 * w6;
    w6 = w8 - w6;
    w8 = 75.0 * w4;
    w6 = w6 - w8;
    w9 = w2 * w2;
    w9 = w9 + 1e-06;
    w9 = sqrt(w9);
    w10 = 10.0 * w9;
    w11 = yd[1] * yd[1];
    w11 = w11 + 1e-06;
    w11 = sqrt(w11);
    w12 = 0.4 * w11;
    w10 = w10 + w12;
    w10 = w10 + 0.01;
    w10 = w10 + 0.002;
    w10 = w10 + 0.1;
    w12 = w10 * w10;
    w13 = w12 * w7;
    w13 = 1.25 * w13;
    w6 = w6 - w13;
    w6 = w3 + w6;
    w6 = x[2] - w6;
    w14 = (-1200.0) * w6;
    w14 = w14 - w7;
    w4 = (-20.0) * w4;
    w4 = w4 + w7;
    w5 = w5 + w4;
    w10 = w10 + w10;
    w15 = w2 + w2;
    w0 = w15 * w0;
    w9 = w9 + w9;
    w0 = w0 / w9;
    w0 = 10.0 * w0;
    w0 = w10 * w0;
    w0 = w5 * w0;
    w0 = 1.25 * w0;
    w0 = w0 * yd[1];
    w9 = yd[1] / w11;
    w9 = 0.4 * w9;
    w9 = w10 * w9;
    w5 = w5 * w9;
    w5 = 1.25 * w5;
    w5 = w5 * yd[2];
    w0 = w0 + w5;
    w0 = w14 - w0;
    w4 = 325.0 * w4;
    w0 = w0 + w4;
    w4 = 1.25 * w12;
    w4 = (-40.70833333333333) - w4;
    w5 = 20.708333333333332 * w7;
    w5 = w6 - w5;
    w5 = w5 - w8;
    w5 = w5 - w13;
    w5 = w4 * w5;
    w0 = w0 + w5;
    w0 = w1 + w0;
    w1 = w4 * w2;
    w5 = fabs(w1);
    w5 = 10.0 * w5;
    w8 = w4 * yd[1];
    w9 = fabs(w8);
    w9 = 0.4 * w9;
    w5 = w5 + w9;
    w9 = fabs(w3);
    w9 = 10.0 * w9;
    w5 = w5 + w9;
    w5 = w5 + 2.0;
    w5 = w5 + 0.1;
    w4 = fabs(w4);
    w4 = 0.1 * w4;
    w4 = w5 + w4;
    w4 = w4 * w4;
    w4 = w4 * w6;
    w4 = 0.0125 * w4;
    w0 = w0 - w4;
    w1 = w1 * w6;
    w4 = w2 * w7;
    w1 = w1 - w4;
    w1 = 0.002 * w1;
    w1 = theta_hat[0] + w1;
    w1 = ((w1 >= 5.0) ? w1 : 5.0);
    w1 = ((w1 <= 15.0) ? w1 : 15.0);
    w4 = w1 - theta_hat[0];
    w2 = w2 * w4;
    w4 = w8 * w6;
    w5 = yd[1] * w7;
    w4 = w4 - w5;
    w4 = 0.002 * w4;
    w4 = theta_hat[1] + w4;
    w4 = ((w4 >= 0.1) ? w4 : 0.1);
    w4 = ((w4 <= 0.5) ? w4 : 0.5);
    w5 = w4 - theta_hat[1];
    w5 = yd[1] * w5;
    w2 = w2 + w5;
    w2 = w2 / 0.0001;
    w0 = w0 + w2;
    w2 = w3 * w6;
    w2 = 0.02 * w2;
    w2 = theta_hat[2] - w2;
    w2 = ((w2 >= 20.0) ? w2 : 20.0);
    w2 = ((w2 <= 30.0) ? w2 : 30.0);
    w3 = 0.1 * w6;
    w3 = theta_hat[3] + w3;
    w3 = ((w3 >= (-1.0)) ? w3 : (-1.0));
    w3 = ((w3 <= 1.0) ? w3 : 1.0);
    /* outputs */
    u[0] = w0;
    theta_next[0] = w1;
    theta_next[1] = w4;
    theta_next[2] = w2;
    theta_next[3] = w3;
    (void)xc_next;
}

/* x_c(0) of [27] (0 CasADi instructions) */
/* xc0: (x0[3], yd0[4]) -> (xc0[0]) */
DCARC_PENDULUM_ACTUATOR__INLINE
void dcarc_pendulum_actuator__k_xc0(const dcarc_real *x0, const dcarc_real *yd0, dcarc_real *xc0)
{
    /* inputs */
    (void)x0;
    (void)yd0;
    /* intermediate terms (0) */
    /* outputs */
    (void)xc0;
}

/* y_d(t) and its derivatives (28 CasADi instructions) */
/* reference: (t) -> (yd[4]) */
DCARC_PENDULUM_ACTUATOR__INLINE
void dcarc_pendulum_actuator__k_reference(const dcarc_real *t, dcarc_real *yd)
{
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
    dcarc_real w4;
    dcarc_real w5;
    /* inputs */
    /* intermediate terms (17) */
    w0 = sin(t[0]);
    w0 = 0.3 * w0;
    w1 = 2.3 * t[0];
    w2 = sin(w1);
    w3 = 0.1 * w2;
    w3 = w0 + w3;
    w4 = cos(t[0]);
    w4 = 0.3 * w4;
    w1 = cos(w1);
    w5 = 0.22999999999999998 * w1;
    w5 = w4 + w5;
    w2 = 0.5289999999999999 * w2;
    w0 = w0 + w2;
    w0 = -w0;
    w1 = 1.2166999999999997 * w1;
    w1 = w4 + w1;
    w1 = -w1;
    /* outputs */
    yd[0] = w3;
    yd[1] = w5;
    yd[2] = w0;
    yd[3] = w1;
}

#ifdef DCARC_DIAG

/* as control, with the diagnostic outputs of the law (DCARC_DIAG builds) (235 CasADi
 * instructions) */
/* control_diag: (t, x[3], xc[0], theta_hat[4], yd[4]) -> (u, theta_next[4], xc_next[0], tau[4],
 * xi, x_xi, z_u, alpha, alpha_a, alpha_s, alpha_s2, k_s1, k_su, k_su_required, h_u,
 * gain_total_u, dalpha_dxi, dalpha_dxxi, dalpha_dt, v_a, v_s1, v_s2, v_s3, phi_alpha[4],
 * phi_d[4], phi_ud[4]) */
DCARC_PENDULUM_ACTUATOR__INLINE
void dcarc_pendulum_actuator__k_control_diag(const dcarc_real *t, const dcarc_real *x,
                                             const dcarc_real *xc, const dcarc_real *theta_hat,
                                             const dcarc_real *yd, dcarc_real *u,
                                             dcarc_real *theta_next, dcarc_real *xc_next,
                                             dcarc_real *tau, dcarc_real *xi, dcarc_real *x_xi,
                                             dcarc_real *z_u, dcarc_real *alpha,
                                             dcarc_real *alpha_a, dcarc_real *alpha_s,
                                             dcarc_real *alpha_s2, dcarc_real *k_s1,
                                             dcarc_real *k_su, dcarc_real *k_su_required,
                                             dcarc_real *h_u, dcarc_real *gain_total_u,
                                             dcarc_real *dalpha_dxi, dcarc_real *dalpha_dxxi,
                                             dcarc_real *dalpha_dt, dcarc_real *v_a,
                                             dcarc_real *v_s1, dcarc_real *v_s2, dcarc_real *v_s3,
                                             dcarc_real *phi_alpha, dcarc_real *phi_d,
                                             dcarc_real *phi_ud)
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
    dcarc_real w22;
    dcarc_real w23;
    dcarc_real w24;
    dcarc_real w25;
    dcarc_real w26;
    dcarc_real w27;
    dcarc_real w28;
    /* inputs */
    (void)t;
    (void)xc;
    /* intermediate terms (152) */
    w0 = cos(yd[0]);
    w1 = w0 * theta_hat[0];
    w1 = w1 * yd[1];
    w2 = theta_hat[1] * yd[2];
    w1 = w1 + w2;
    w1 = w1 + yd[3];
    w2 = sin(yd[0]);
    w3 = w2 * theta_hat[0];
    w4 = yd[1] * theta_hat[1];
    w3 = w3 + w4;
    w3 = yd[2] + w3;
    w4 = w3 * theta_hat[2];
    w4 = theta_hat[3] - w4;
    w1 = w1 - w4;
    w4 = x[0] - yd[0];
    w5 = 20.0 * w4;
    w6 = x[1] - yd[1];
    w7 = w5 + w6;
    w8 = (-20.708333333333332) * w7;
    w6 = 20.0 * w6;
    w6 = w8 - w6;
    w8 = 75.0 * w4;
    w6 = w6 - w8;
    w9 = w2 * w2;
    w9 = w9 + 1e-06;
    w9 = sqrt(w9);
    w10 = 10.0 * w9;
    w11 = yd[1] * yd[1];
    w11 = w11 + 1e-06;
    w11 = sqrt(w11);
    w12 = 0.4 * w11;
    w10 = w10 + w12;
    w10 = w10 + 0.01;
    w10 = w10 + 0.002;
    w10 = w10 + 0.1;
    w12 = w10 * w10;
    w13 = w12 * w7;
    w13 = 1.25 * w13;
    w6 = w6 - w13;
    w14 = w3 + w6;
    w15 = x[2] - w14;
    w16 = (-1200.0) * w15;
    w16 = w16 - w7;
    w17 = (-20.0) * w4;
    w17 = w17 + w7;
    w5 = w5 + w17;
    w10 = w10 + w10;
    w18 = w2 + w2;
    w0 = w18 * w0;
    w9 = w9 + w9;
    w0 = w0 / w9;
    w0 = 10.0 * w0;
    w0 = w10 * w0;
    w0 = w5 * w0;
    w0 = 1.25 * w0;
    w0 = w0 * yd[1];
    w9 = yd[1] / w11;
    w9 = 0.4 * w9;
    w9 = w10 * w9;
    w5 = w5 * w9;
    w5 = 1.25 * w5;
    w5 = w5 * yd[2];
    w0 = w0 + w5;
    w5 = w16 - w0;
    w9 = 325.0 * w17;
    w5 = w5 + w9;
    w9 = 1.25 * w12;
    w10 = (-40.70833333333333) - w9;
    w11 = 20.708333333333332 * w7;
    w11 = w15 - w11;
    w8 = w11 - w8;
    w8 = w8 - w13;
    w8 = w10 * w8;
    w5 = w5 + w8;
    w8 = w1 + w5;
    w11 = w10 * w2;
    w12 = fabs(w11);
    w12 = 10.0 * w12;
    w16 = w10 * yd[1];
    w17 = fabs(w16);
    w17 = 0.4 * w17;
    w12 = w12 + w17;
    w17 = fabs(w3);
    w17 = 10.0 * w17;
    w12 = w12 + w17;
    w12 = w12 + 2.0;
    w12 = w12 + 0.1;
    w17 = fabs(w10);
    w18 = 0.1 * w17;
    w12 = w12 + w18;
    w18 = w12 * w12;
    w19 = w18 * w15;
    w19 = 0.0125 * w19;
    w8 = w8 - w19;
    w20 = w11 * w15;
    w21 = w2 * w7;
    w20 = w20 - w21;
    w21 = 0.002 * w20;
    w21 = theta_hat[0] + w21;
    w21 = ((w21 >= 5.0) ? w21 : 5.0);
    w21 = ((w21 <= 15.0) ? w21 : 15.0);
    w22 = w21 - theta_hat[0];
    w22 = w2 * w22;
    w23 = w16 * w15;
    w24 = yd[1] * w7;
    w23 = w23 - w24;
    w24 = 0.002 * w23;
    w24 = theta_hat[1] + w24;
    w24 = ((w24 >= 0.1) ? w24 : 0.1);
    w24 = ((w24 <= 0.5) ? w24 : 0.5);
    w25 = w24 - theta_hat[1];
    w25 = yd[1] * w25;
    w22 = w22 + w25;
    w22 = w22 / 0.0001;
    w8 = w8 + w22;
    w25 = w3 * w15;
    w26 = 0.02 * w25;
    w26 = theta_hat[2] - w26;
    w26 = ((w26 >= 20.0) ? w26 : 20.0);
    w26 = ((w26 <= 30.0) ? w26 : 30.0);
    w27 = 0.1 * w15;
    w27 = theta_hat[3] + w27;
    w27 = ((w27 >= (-1.0)) ? w27 : (-1.0));
    w27 = ((w27 <= 1.0) ? w27 : 1.0);
    w25 = -w25;
    w13 = -w13;
    w9 = 327.53956769034454 + w9;
    w9 = 30.0 * w9;
    w28 = 0.5 * w17;
    w28 = w9 + w28;
    w28 = w28 * w28;
    w28 = w28 / 40.0;
    w28 = 50.0 + w28;
    w17 = 25.0 * w17;
    w9 = w9 + w17;
    w9 = w9 * w9;
    w9 = w9 / 1500.0;
    w9 = w28 + w9;
    w17 = 0.0125 * w18;
    w17 = 1200.0 + w17;
    w18 = 20.0 * w11;
    w18 = w2 * w18;
    w28 = 20.0 * w16;
    w28 = yd[1] * w28;
    w18 = w18 + w28;
    w18 = fabs(w18);
    w17 = w17 + w18;
    w0 = -w0;
    w18 = -w19;
    w19 = -w3;
    w2 = -w2;
    w28 = -yd[1];
    /* outputs */
    u[0] = w8;
    theta_next[0] = w21;
    theta_next[1] = w24;
    theta_next[2] = w26;
    theta_next[3] = w27;
    (void)xc_next;
    tau[0] = w20;
    tau[1] = w23;
    tau[2] = w25;
    tau[3] = w15;
    xi[0] = w7;
    x_xi[0] = w4;
    z_u[0] = w15;
    alpha[0] = w14;
    alpha_a[0] = w3;
    alpha_s[0] = w6;
    alpha_s2[0] = w13;
    k_s1[0] = 20.708333333333332;
    k_su[0] = 1200.0;
    k_su_required[0] = w9;
    h_u[0] = w12;
    gain_total_u[0] = w17;
    dalpha_dxi[0] = w10;
    dalpha_dxxi[0] = 325.0;
    dalpha_dt[0] = w0;
    v_a[0] = w1;
    v_s1[0] = w5;
    v_s2[0] = w18;
    v_s3[0] = w22;
    phi_alpha[0] = w11;
    phi_alpha[1] = w16;
    phi_alpha[2] = w19;
    phi_alpha[3] = 1.0;
    phi_d[0] = w2;
    phi_d[1] = w28;
    phi_d[2] = 0.0;
    phi_d[3] = 0.0;
    phi_ud[0] = 0.0;
    phi_ud[1] = 0.0;
    phi_ud[2] = w19;
    phi_ud[3] = 1.0;
}
#endif

#endif /* DCARC_PENDULUM_ACTUATOR__KERNEL_H */
