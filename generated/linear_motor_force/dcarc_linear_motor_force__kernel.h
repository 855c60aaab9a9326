/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 10a61a30e81c113746c6b5e1e2893b7ae275d9cdf815b09f1e58f8d97a0a769b */
#ifndef DCARC_LINEAR_MOTOR_FORCE__KERNEL_H
#define DCARC_LINEAR_MOTOR_FORCE__KERNEL_H

/* Internal: the control law, printed by dcarc-gen from CasADi's SX instruction list after
 * common-subexpression elimination (double precision literals and math), for
 * dcarc_linear_motor_force.c. Not part of the API: every symbol here is named
 * dcarc_linear_motor_force__k_* (two underscores, so that no other controller's names can
 * collide with them). The functions are static inline, defined here: the compiler puts the law
 * into the API function that calls it (no call, no argument copies, no temporaries between the
 * two), and no symbol of them leaves the file that includes this one. */
#include <math.h>

#include "dcarc_linear_motor_force.h"

/* How the law's functions are defined: static inline, and with GCC or Clang always inlined
 * unless the build optimises for size (-Os). Define DCARC_LINEAR_MOTOR_FORCE_NOINLINE to keep
 * them out of line (e.g. to profile the law on its own). */
#if defined(DCARC_LINEAR_MOTOR_FORCE_NOINLINE) && defined(__GNUC__)
#define DCARC_LINEAR_MOTOR_FORCE__INLINE static __attribute__((noinline, unused))
#elif defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define DCARC_LINEAR_MOTOR_FORCE__INLINE static inline __attribute__((always_inline))
#else
#define DCARC_LINEAR_MOTOR_FORCE__INLINE static inline
#endif

/* v of [46] (backstepping), theta_hat and x_c after one sample from (t, x, x_c, theta_hat,
 * y_d): projection [4], ZOH of [24] (169 CasADi instructions) */
/* control: (t, x[3], xc[0], theta_hat[4], yd[4]) -> (u, theta_next[4], xc_next[0]) */
DCARC_LINEAR_MOTOR_FORCE__INLINE
void dcarc_linear_motor_force__k_control(const dcarc_real *t, const dcarc_real *x,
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
    /* intermediate terms (125) */
    w0 = yd[1] + yd[1];
    w0 = tanh(w0);
    w1 = w0 * w0;
    w2 = 1.0 - w1;
    w2 = w2 + w2;
    w3 = theta_hat[1] * w2;
    w3 = theta_hat[0] + w3;
    w3 = w3 * yd[2];
    w3 = w3 + yd[3];
    w4 = yd[1] * theta_hat[0];
    w5 = w0 * theta_hat[1];
    w4 = w4 + w5;
    w4 = w4 + theta_hat[2];
    w4 = yd[2] + w4;
    w5 = w4 * theta_hat[3];
    w3 = w3 + w5;
    w5 = x[0] - yd[0];
    w6 = 40.0 * w5;
    w7 = x[1] - yd[1];
    w8 = w6 + w7;
    w9 = (-24.853333333333335) * w8;
    w7 = 40.0 * w7;
    w7 = w9 - w7;
    w9 = 375.0 * w5;
    w7 = w7 - w9;
    w10 = yd[1] * yd[1];
    w10 = w10 + 1e-06;
    w10 = sqrt(w10);
    w11 = 1.5 * w10;
    w1 = w1 + 1e-06;
    w1 = sqrt(w1);
    w12 = 0.9 * w1;
    w11 = w11 + w12;
    w11 = w11 + 1.000000499999875;
    w11 = w11 + 0.02;
    w11 = w11 + 0.2;
    w12 = w11 * w11;
    w13 = w12 * w8;
    w13 = 25.0 * w13;
    w7 = w7 - w13;
    w7 = w4 + w7;
    w7 = x[2] - w7;
    w14 = (-1000.0) * w7;
    w14 = w14 - w8;
    w5 = (-40.0) * w5;
    w5 = w5 + w8;
    w6 = w6 + w5;
    w11 = w11 + w11;
    w10 = yd[1] / w10;
    w10 = 1.5 * w10;
    w15 = w0 + w0;
    w2 = w15 * w2;
    w1 = w1 + w1;
    w1 = w2 / w1;
    w1 = 0.9 * w1;
    w1 = w10 + w1;
    w1 = w11 * w1;
    w1 = w6 * w1;
    w1 = 25.0 * w1;
    w1 = w1 * yd[2];
    w1 = w14 - w1;
    w2 = 1225.0 * w5;
    w1 = w1 + w2;
    w2 = 25.0 * w12;
    w2 = (-64.85333333333334) - w2;
    w5 = 24.853333333333335 * w8;
    w5 = w7 - w5;
    w5 = w5 - w9;
    w5 = w5 - w13;
    w5 = w2 * w5;
    w1 = w1 + w5;
    w1 = w3 + w1;
    w3 = w2 * yd[1];
    w5 = fabs(w3);
    w5 = 1.5 * w5;
    w6 = w2 * w0;
    w9 = fabs(w6);
    w9 = 0.9 * w9;
    w5 = w5 + w9;
    w9 = fabs(w2);
    w5 = w5 + w9;
    w10 = fabs(w4);
    w10 = 20.0 * w10;
    w5 = w5 + w10;
    w5 = w5 + 0.1;
    w9 = 0.2 * w9;
    w5 = w5 + w9;
    w5 = w5 * w5;
    w5 = w5 * w7;
    w5 = 0.005 * w5;
    w1 = w1 - w5;
    w3 = w3 * w7;
    w5 = yd[1] * w8;
    w3 = w3 - w5;
    w3 = 2.5e-05 * w3;
    w3 = theta_hat[0] + w3;
    w3 = ((w3 >= 0.5) ? w3 : 0.5);
    w3 = ((w3 <= 2.0) ? w3 : 2.0);
    w5 = w3 - theta_hat[0];
    w5 = yd[1] * w5;
    w6 = w6 * w7;
    w9 = w0 * w8;
    w6 = w6 - w9;
    w6 = 2.5e-05 * w6;
    w6 = theta_hat[1] + w6;
    w6 = ((w6 >= 0.1) ? w6 : 0.1);
    w6 = ((w6 <= 1.0) ? w6 : 1.0);
    w9 = w6 - theta_hat[1];
    w0 = w0 * w9;
    w0 = w5 + w0;
    w2 = w2 * w7;
    w2 = w2 - w8;
    w2 = 0.000125 * w2;
    w2 = theta_hat[2] + w2;
    w2 = ((w2 >= (-0.5)) ? w2 : (-0.5));
    w2 = ((w2 <= 0.5) ? w2 : 0.5);
    w5 = w2 - theta_hat[2];
    w0 = w0 + w5;
    w0 = w0 / 0.0001;
    w0 = w1 + w0;
    w1 = w4 * w7;
    w1 = 5e-06 * w1;
    w1 = theta_hat[3] - w1;
    w1 = ((w1 >= 50.0) ? w1 : 50.0);
    w1 = ((w1 <= 70.0) ? w1 : 70.0);
    /* outputs */
    u[0] = w0;
    theta_next[0] = w3;
    theta_next[1] = w6;
    theta_next[2] = w2;
    theta_next[3] = w1;
    (void)xc_next;
}

/* x_c(0) of [27] (0 CasADi instructions) */
/* xc0: (x0[3], yd0[4]) -> (xc0[0]) */
DCARC_LINEAR_MOTOR_FORCE__INLINE
void dcarc_linear_motor_force__k_xc0(const dcarc_real *x0, const dcarc_real *yd0, dcarc_real *xc0)
{
    /* inputs */
    (void)x0;
    (void)yd0;
    /* intermediate terms (0) */
    /* outputs */
    (void)xc0;
}

/* y_d(t) and its derivatives (58 CasADi instructions) */
/* reference: (t) -> (yd[4]) */
DCARC_LINEAR_MOTOR_FORCE__INLINE
void dcarc_linear_motor_force__k_reference(const dcarc_real *t, dcarc_real *yd)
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
    /* inputs */
    /* intermediate terms (45) */
    w0 = 3.141592653589793 * t[0];
    w1 = sin(w0);
    w2 = 0.1 * w1;
    w3 = t[0] * t[0];
    w3 = (-4.0) * w3;
    w3 = exp(w3);
    w4 = 1.0 - w3;
    w5 = w2 * w4;
    w0 = cos(w0);
    w6 = 0.3141592653589793 * w0;
    w7 = w4 * w6;
    w8 = (-8.0) * t[0];
    w9 = w3 * w8;
    w10 = w2 * w9;
    w7 = w7 - w10;
    w10 = w6 * w9;
    w1 = 0.9869604401089358 * w1;
    w11 = w4 * w1;
    w10 = w10 + w11;
    w11 = w9 * w6;
    w12 = w8 * w9;
    w3 = (-8.0) * w3;
    w3 = w12 + w3;
    w12 = w2 * w3;
    w11 = w11 + w12;
    w10 = w10 + w11;
    w10 = -w10;
    w11 = w6 * w3;
    w12 = w9 * w1;
    w11 = w11 - w12;
    w0 = 3.100627668029982 * w0;
    w0 = w4 * w0;
    w1 = w1 * w9;
    w0 = w0 - w1;
    w0 = w11 + w0;
    w1 = w3 * w6;
    w4 = (-8.0) * w9;
    w3 = w8 * w3;
    w3 = w4 + w3;
    w3 = w3 + w4;
    w2 = w2 * w3;
    w1 = w1 + w2;
    w1 = w11 + w1;
    w0 = w0 + w1;
    w0 = -w0;
    /* outputs */
    yd[0] = w5;
    yd[1] = w7;
    yd[2] = w10;
    yd[3] = w0;
}

#ifdef DCARC_DIAG

/* as control, with the diagnostic outputs of the law (DCARC_DIAG builds) (244 CasADi
 * instructions) */
/* control_diag: (t, x[3], xc[0], theta_hat[4], yd[4]) -> (u, theta_next[4], xc_next[0], tau[4],
 * xi, x_xi, z_u, alpha, alpha_a, alpha_s, alpha_s2, k_s1, k_su, k_su_required, h_u,
 * gain_total_u, dalpha_dxi, dalpha_dxxi, dalpha_dt, v_a, v_s1, v_s2, v_s3, phi_alpha[4],
 * phi_d[4], phi_ud[4]) */
DCARC_LINEAR_MOTOR_FORCE__INLINE
void dcarc_linear_motor_force__k_control_diag(const dcarc_real *t, const dcarc_real *x,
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
                                              dcarc_real *v_s1, dcarc_real *v_s2,
                                              dcarc_real *v_s3, dcarc_real *phi_alpha,
                                              dcarc_real *phi_d, dcarc_real *phi_ud)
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
    dcarc_real w29;
    /* inputs */
    (void)t;
    (void)xc;
    /* intermediate terms (155) */
    w0 = yd[1] + yd[1];
    w0 = tanh(w0);
    w1 = w0 * w0;
    w2 = 1.0 - w1;
    w2 = w2 + w2;
    w3 = theta_hat[1] * w2;
    w3 = theta_hat[0] + w3;
    w3 = w3 * yd[2];
    w3 = w3 + yd[3];
    w4 = yd[1] * theta_hat[0];
    w5 = w0 * theta_hat[1];
    w4 = w4 + w5;
    w4 = w4 + theta_hat[2];
    w4 = yd[2] + w4;
    w5 = w4 * theta_hat[3];
    w3 = w3 + w5;
    w5 = x[0] - yd[0];
    w6 = 40.0 * w5;
    w7 = x[1] - yd[1];
    w8 = w6 + w7;
    w9 = (-24.853333333333335) * w8;
    w7 = 40.0 * w7;
    w7 = w9 - w7;
    w9 = 375.0 * w5;
    w7 = w7 - w9;
    w10 = yd[1] * yd[1];
    w10 = w10 + 1e-06;
    w10 = sqrt(w10);
    w11 = 1.5 * w10;
    w1 = w1 + 1e-06;
    w1 = sqrt(w1);
    w12 = 0.9 * w1;
    w11 = w11 + w12;
    w11 = w11 + 1.000000499999875;
    w11 = w11 + 0.02;
    w11 = w11 + 0.2;
    w12 = w11 * w11;
    w13 = w12 * w8;
    w13 = 25.0 * w13;
    w7 = w7 - w13;
    w14 = w4 + w7;
    w15 = x[2] - w14;
    w16 = (-1000.0) * w15;
    w16 = w16 - w8;
    w17 = (-40.0) * w5;
    w17 = w17 + w8;
    w6 = w6 + w17;
    w11 = w11 + w11;
    w10 = yd[1] / w10;
    w10 = 1.5 * w10;
    w18 = w0 + w0;
    w2 = w18 * w2;
    w1 = w1 + w1;
    w1 = w2 / w1;
    w1 = 0.9 * w1;
    w1 = w10 + w1;
    w1 = w11 * w1;
    w1 = w6 * w1;
    w1 = 25.0 * w1;
    w1 = w1 * yd[2];
    w2 = w16 - w1;
    w6 = 1225.0 * w17;
    w2 = w2 + w6;
    w6 = 25.0 * w12;
    w10 = (-64.85333333333334) - w6;
    w11 = 24.853333333333335 * w8;
    w11 = w15 - w11;
    w9 = w11 - w9;
    w9 = w9 - w13;
    w9 = w10 * w9;
    w2 = w2 + w9;
    w9 = w3 + w2;
    w11 = w10 * yd[1];
    w12 = fabs(w11);
    w12 = 1.5 * w12;
    w16 = w10 * w0;
    w17 = fabs(w16);
    w17 = 0.9 * w17;
    w12 = w12 + w17;
    w17 = fabs(w10);
    w12 = w12 + w17;
    w18 = fabs(w4);
    w18 = 20.0 * w18;
    w12 = w12 + w18;
    w12 = w12 + 0.1;
    w18 = 0.2 * w17;
    w12 = w12 + w18;
    w18 = w12 * w12;
    w19 = w18 * w15;
    w19 = 0.005 * w19;
    w9 = w9 - w19;
    w20 = w11 * w15;
    w21 = yd[1] * w8;
    w20 = w20 - w21;
    w21 = 2.5e-05 * w20;
    w21 = theta_hat[0] + w21;
    w21 = ((w21 >= 0.5) ? w21 : 0.5);
    w21 = ((w21 <= 2.0) ? w21 : 2.0);
    w22 = w21 - theta_hat[0];
    w22 = yd[1] * w22;
    w23 = w16 * w15;
    w24 = w0 * w8;
    w23 = w23 - w24;
    w24 = 2.5e-05 * w23;
    w24 = theta_hat[1] + w24;
    w24 = ((w24 >= 0.1) ? w24 : 0.1);
    w24 = ((w24 <= 1.0) ? w24 : 1.0);
    w25 = w24 - theta_hat[1];
    w25 = w0 * w25;
    w22 = w22 + w25;
    w25 = w10 * w15;
    w25 = w25 - w8;
    w26 = 0.000125 * w25;
    w26 = theta_hat[2] + w26;
    w26 = ((w26 >= (-0.5)) ? w26 : (-0.5));
    w26 = ((w26 <= 0.5) ? w26 : 0.5);
    w27 = w26 - theta_hat[2];
    w22 = w22 + w27;
    w22 = w22 / 0.0001;
    w9 = w9 + w22;
    w27 = w4 * w15;
    w28 = 5e-06 * w27;
    w28 = theta_hat[3] - w28;
    w28 = ((w28 >= 50.0) ? w28 : 50.0);
    w28 = ((w28 <= 70.0) ? w28 : 70.0);
    w27 = -w27;
    w13 = -w13;
    w6 = 1226.7155150418716 + w6;
    w6 = 70.0 * w6;
    w29 = 4.000000000000001 * w17;
    w29 = w6 + w29;
    w29 = w29 * w29;
    w29 = w29 / 40.0;
    w29 = 90.0 + w29;
    w17 = 160.00000000000003 * w17;
    w6 = w6 + w17;
    w6 = w6 * w6;
    w6 = w6 / 15000.0;
    w6 = w29 + w6;
    w17 = 0.005 * w18;
    w17 = 1000.0 + w17;
    w18 = 0.25 * w11;
    w18 = yd[1] * w18;
    w29 = 0.25 * w16;
    w29 = w0 * w29;
    w18 = w18 + w29;
    w29 = 1.25 * w10;
    w18 = w18 + w29;
    w18 = fabs(w18);
    w17 = w17 + w18;
    w1 = -w1;
    w18 = -w19;
    w19 = -w4;
    w29 = -yd[1];
    w0 = -w0;
    /* outputs */
    u[0] = w9;
    theta_next[0] = w21;
    theta_next[1] = w24;
    theta_next[2] = w26;
    theta_next[3] = w28;
    (void)xc_next;
    tau[0] = w20;
    tau[1] = w23;
    tau[2] = w25;
    tau[3] = w27;
    xi[0] = w8;
    x_xi[0] = w5;
    z_u[0] = w15;
    alpha[0] = w14;
    alpha_a[0] = w4;
    alpha_s[0] = w7;
    alpha_s2[0] = w13;
    k_s1[0] = 24.853333333333335;
    k_su[0] = 1000.0;
    k_su_required[0] = w6;
    h_u[0] = w12;
    gain_total_u[0] = w17;
    dalpha_dxi[0] = w10;
    dalpha_dxxi[0] = 1225.0;
    dalpha_dt[0] = w1;
    v_a[0] = w3;
    v_s1[0] = w2;
    v_s2[0] = w18;
    v_s3[0] = w22;
    phi_alpha[0] = w11;
    phi_alpha[1] = w16;
    phi_alpha[2] = w10;
    phi_alpha[3] = w19;
    phi_d[0] = w29;
    phi_d[1] = w0;
    phi_d[2] = -1.0;
    phi_d[3] = 0.0;
    phi_ud[0] = 0.0;
    phi_ud[1] = 0.0;
    phi_ud[2] = 0.0;
    phi_ud[3] = w19;
}
#endif

#endif /* DCARC_LINEAR_MOTOR_FORCE__KERNEL_H */
