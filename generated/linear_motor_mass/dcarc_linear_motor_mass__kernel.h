/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 c6365a38e7053fb8255fd4bc41f4033d04c135a14b0f9d095ada2d064a7e2a83 */
#ifndef DCARC_LINEAR_MOTOR_MASS__KERNEL_H
#define DCARC_LINEAR_MOTOR_MASS__KERNEL_H

/* Internal: the control law, printed by dcarc-gen from CasADi's SX instruction list after
 * common-subexpression elimination (double precision literals and math), for
 * dcarc_linear_motor_mass.c. Not part of the API: every symbol here is named
 * dcarc_linear_motor_mass__k_* (two underscores, so that no other controller's names can
 * collide with them). The functions are static inline, defined here: the compiler puts the law
 * into the API function that calls it (no call, no argument copies, no temporaries between the
 * two), and no symbol of them leaves the file that includes this one. */
#include <math.h>

#include "dcarc_linear_motor_mass.h"

/* How the law's functions are defined: static inline, and with GCC or Clang always inlined
 * unless the build optimises for size (-Os). Define DCARC_LINEAR_MOTOR_MASS_NOINLINE to keep
 * them out of line (e.g. to profile the law on its own). */
#if defined(DCARC_LINEAR_MOTOR_MASS_NOINLINE) && defined(__GNUC__)
#define DCARC_LINEAR_MOTOR_MASS__INLINE static __attribute__((noinline, unused))
#elif defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define DCARC_LINEAR_MOTOR_MASS__INLINE static inline __attribute__((always_inline))
#else
#define DCARC_LINEAR_MOTOR_MASS__INLINE static inline
#endif

/* u of [33], theta_hat and x_c after one sample from (t, x, x_c, theta_hat, y_d): projection
 * [4], ZOH of [24] (116 CasADi instructions) */
/* control: (t, x[2], xc[0], theta_hat[6], yd[3]) -> (u, theta_next[6], xc_next[0]) */
DCARC_LINEAR_MOTOR_MASS__INLINE
void dcarc_linear_motor_mass__k_control(const dcarc_real *t, const dcarc_real *x,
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
    (void)xc;
    /* intermediate terms (75) */
    w0 = theta_hat[0] * yd[2];
    w1 = 6.283185307179586 * yd[0];
    w1 = w1 / 0.06;
    w2 = sin(w1);
    w3 = w2 * theta_hat[3];
    w4 = yd[1] * theta_hat[1];
    w5 = yd[1] / 0.1;
    w5 = tanh(w5);
    w6 = w5 * theta_hat[2];
    w4 = w4 + w6;
    w3 = w3 - w4;
    w1 = cos(w1);
    w4 = w1 * theta_hat[4];
    w3 = w3 + w4;
    w3 = w3 + theta_hat[5];
    w0 = w0 - w3;
    w3 = x[0] - yd[0];
    w4 = 11.42 * w3;
    w6 = x[1] - yd[1];
    w4 = w4 + w6;
    w7 = (-9.148214875946305) * w4;
    w6 = 0.6281000000000001 * w6;
    w6 = w7 - w6;
    w3 = 6.057114875946305 * w3;
    w3 = w6 - w3;
    w0 = w0 + w3;
    w3 = fabs(yd[2]);
    w3 = 0.060000000000000005 * w3;
    w6 = fabs(yd[1]);
    w6 = 0.24999999999999997 * w6;
    w3 = w3 + w6;
    w6 = fabs(w5);
    w6 = 0.04999999999999999 * w6;
    w3 = w3 + w6;
    w6 = fabs(w2);
    w6 = 0.04 * w6;
    w3 = w3 + w6;
    w6 = fabs(w1);
    w6 = 0.04 * w6;
    w3 = w3 + w6;
    w3 = w3 + 0.2;
    w3 = w3 + 0.05;
    w3 = w3 * w3;
    w3 = w3 * w4;
    w3 = 1.8011527377521612 * w3;
    w0 = w0 - w3;
    w3 = yd[2] * w4;
    w3 = 0.0005 * w3;
    w3 = theta_hat[0] - w3;
    w3 = ((w3 >= 0.025) ? w3 : 0.025);
    w3 = ((w3 <= 0.085) ? w3 : 0.085);
    w6 = yd[1] * w4;
    w6 = 0.025 * w6;
    w6 = theta_hat[1] - w6;
    w6 = ((w6 >= 0.1) ? w6 : 0.1);
    w6 = ((w6 <= 0.35) ? w6 : 0.35);
    w5 = w5 * w4;
    w5 = 0.025 * w5;
    w5 = theta_hat[2] - w5;
    w5 = ((w5 >= 0.1) ? w5 : 0.1);
    w5 = ((w5 <= 0.15) ? w5 : 0.15);
    w2 = w2 * w4;
    w2 = 0.0025 * w2;
    w2 = theta_hat[3] + w2;
    w2 = ((w2 >= (-0.02)) ? w2 : (-0.02));
    w2 = ((w2 <= 0.02) ? w2 : 0.02);
    w1 = w1 * w4;
    w1 = 0.0025 * w1;
    w1 = theta_hat[4] + w1;
    w1 = ((w1 >= (-0.02)) ? w1 : (-0.02));
    w1 = ((w1 <= 0.02) ? w1 : 0.02);
    w4 = 0.025 * w4;
    w4 = theta_hat[5] + w4;
    w4 = ((w4 >= (-0.1)) ? w4 : (-0.1));
    w4 = ((w4 <= 0.1) ? w4 : 0.1);
    /* outputs */
    u[0] = w0;
    theta_next[0] = w3;
    theta_next[1] = w6;
    theta_next[2] = w5;
    theta_next[3] = w2;
    theta_next[4] = w1;
    theta_next[5] = w4;
    (void)xc_next;
}

/* x_c(0) of [27] (0 CasADi instructions) */
/* xc0: (x0[2], yd0[3]) -> (xc0[0]) */
DCARC_LINEAR_MOTOR_MASS__INLINE
void dcarc_linear_motor_mass__k_xc0(const dcarc_real *x0, const dcarc_real *yd0, dcarc_real *xc0)
{
    /* inputs */
    (void)x0;
    (void)yd0;
    /* intermediate terms (0) */
    /* outputs */
    (void)xc0;
}

/* y_d(t) and its derivatives (16 CasADi instructions) */
/* reference: (t) -> (yd[3]) */
DCARC_LINEAR_MOTOR_MASS__INLINE
void dcarc_linear_motor_mass__k_reference(const dcarc_real *t, dcarc_real *yd)
{
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    /* inputs */
    /* intermediate terms (7) */
    w0 = 12.566370614359172 * t[0];
    w1 = cos(w0);
    w2 = 1.0 - w1;
    w2 = 0.1 * w2;
    w0 = sin(w0);
    w0 = 1.2566370614359172 * w0;
    w1 = 15.791367041742973 * w1;
    /* outputs */
    yd[0] = w2;
    yd[1] = w0;
    yd[2] = w1;
}

#ifdef DCARC_DIAG

/* as control, with the diagnostic outputs of the law (DCARC_DIAG builds) (161 CasADi
 * instructions) */
/* control_diag: (t, x[2], xc[0], theta_hat[6], yd[3]) -> (u, theta_next[6], xc_next[0], tau[6],
 * xi, x_xi, alpha_a, alpha_s1, alpha_s2, k_s1, k_s1_required, h, gain_total, phi_d[6],
 * phi_x[5]) */
DCARC_LINEAR_MOTOR_MASS__INLINE
void dcarc_linear_motor_mass__k_control_diag(const dcarc_real *t, const dcarc_real *x,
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
    dcarc_real w22;
    dcarc_real w23;
    dcarc_real w24;
    dcarc_real w25;
    dcarc_real w26;
    dcarc_real w27;
    /* inputs */
    (void)t;
    (void)xc;
    /* intermediate terms (92) */
    w0 = theta_hat[0] * yd[2];
    w1 = 6.283185307179586 * yd[0];
    w1 = w1 / 0.06;
    w2 = sin(w1);
    w3 = w2 * theta_hat[3];
    w4 = yd[1] * theta_hat[1];
    w5 = yd[1] / 0.1;
    w5 = tanh(w5);
    w6 = w5 * theta_hat[2];
    w4 = w4 + w6;
    w3 = w3 - w4;
    w1 = cos(w1);
    w4 = w1 * theta_hat[4];
    w3 = w3 + w4;
    w3 = w3 + theta_hat[5];
    w0 = w0 - w3;
    w3 = x[0] - yd[0];
    w4 = 11.42 * w3;
    w6 = x[1] - yd[1];
    w4 = w4 + w6;
    w7 = (-9.148214875946305) * w4;
    w6 = 0.6281000000000001 * w6;
    w6 = w7 - w6;
    w7 = 6.057114875946305 * w3;
    w6 = w6 - w7;
    w7 = w0 + w6;
    w8 = fabs(yd[2]);
    w8 = 0.060000000000000005 * w8;
    w9 = fabs(yd[1]);
    w9 = 0.24999999999999997 * w9;
    w8 = w8 + w9;
    w9 = fabs(w5);
    w9 = 0.04999999999999999 * w9;
    w8 = w8 + w9;
    w9 = fabs(w2);
    w9 = 0.04 * w9;
    w8 = w8 + w9;
    w9 = fabs(w1);
    w9 = 0.04 * w9;
    w8 = w8 + w9;
    w8 = w8 + 0.2;
    w8 = w8 + 0.05;
    w9 = w8 * w8;
    w10 = w9 * w4;
    w10 = 1.8011527377521612 * w10;
    w7 = w7 - w10;
    w11 = yd[2] * w4;
    w12 = 0.0005 * w11;
    w12 = theta_hat[0] - w12;
    w12 = ((w12 >= 0.025) ? w12 : 0.025);
    w12 = ((w12 <= 0.085) ? w12 : 0.085);
    w13 = yd[1] * w4;
    w14 = 0.025 * w13;
    w14 = theta_hat[1] - w14;
    w14 = ((w14 >= 0.1) ? w14 : 0.1);
    w14 = ((w14 <= 0.35) ? w14 : 0.35);
    w15 = w5 * w4;
    w16 = 0.025 * w15;
    w16 = theta_hat[2] - w16;
    w16 = ((w16 >= 0.1) ? w16 : 0.1);
    w16 = ((w16 <= 0.15) ? w16 : 0.15);
    w17 = w2 * w4;
    w18 = 0.0025 * w17;
    w18 = theta_hat[3] + w18;
    w18 = ((w18 >= (-0.02)) ? w18 : (-0.02));
    w18 = ((w18 <= 0.02) ? w18 : 0.02);
    w19 = w1 * w4;
    w20 = 0.0025 * w19;
    w20 = theta_hat[4] + w20;
    w20 = ((w20 >= (-0.02)) ? w20 : (-0.02));
    w20 = ((w20 <= 0.02) ? w20 : 0.02);
    w21 = 0.025 * w4;
    w21 = theta_hat[5] + w21;
    w21 = ((w21 >= (-0.1)) ? w21 : (-0.1));
    w21 = ((w21 <= 0.1) ? w21 : 0.1);
    w11 = -w11;
    w13 = -w13;
    w15 = -w15;
    w10 = -w10;
    w9 = 1.8011527377521612 * w9;
    w9 = 9.148214875946305 + w9;
    w22 = -yd[2];
    w23 = -yd[1];
    w5 = -w5;
    w24 = -x[1];
    w25 = x[1] / 0.1;
    w25 = tanh(w25);
    w25 = -w25;
    w26 = 6.283185307179586 * x[0];
    w26 = w26 / 0.06;
    w27 = sin(w26);
    w26 = cos(w26);
    /* outputs */
    u[0] = w7;
    theta_next[0] = w12;
    theta_next[1] = w14;
    theta_next[2] = w16;
    theta_next[3] = w18;
    theta_next[4] = w20;
    theta_next[5] = w21;
    (void)xc_next;
    tau[0] = w11;
    tau[1] = w13;
    tau[2] = w15;
    tau[3] = w17;
    tau[4] = w19;
    tau[5] = w4;
    xi[0] = w4;
    x_xi[0] = w3;
    alpha_a[0] = w0;
    alpha_s1[0] = w6;
    alpha_s2[0] = w10;
    k_s1[0] = 9.148214875946305;
    k_s1_required[0] = 9.148214875946305;
    h[0] = w8;
    gain_total[0] = w9;
    phi_d[0] = w22;
    phi_d[1] = w23;
    phi_d[2] = w5;
    phi_d[3] = w2;
    phi_d[4] = w1;
    phi_d[5] = 1.0;
    phi_x[0] = w24;
    phi_x[1] = w25;
    phi_x[2] = w27;
    phi_x[3] = w26;
    phi_x[4] = 1.0;
}
#endif

#endif /* DCARC_LINEAR_MOTOR_MASS__KERNEL_H */
