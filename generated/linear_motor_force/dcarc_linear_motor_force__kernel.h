/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 10a61a30e81c113746c6b5e1e2893b7ae275d9cdf815b09f1e58f8d97a0a769b */
#ifndef DCARC_LINEAR_MOTOR_FORCE__KERNEL_H
#define DCARC_LINEAR_MOTOR_FORCE__KERNEL_H

/* Internal: the control law printed from CasADi's instruction list, for
 * dcarc_linear_motor_force.c. Not part of the API: every symbol here is named
 * dcarc_linear_motor_force__k_* (two underscores, so that no other controller's names can
 * collide with them) and hidden from a shared library's exports where the compiler supports it. */
#include "dcarc_linear_motor_force.h"

#if defined(__GNUC__) && !defined(_WIN32) && !defined(__CYGWIN__)
#define DCARC_LINEAR_MOTOR_FORCE__INTERNAL __attribute__((visibility("hidden")))
#else
#define DCARC_LINEAR_MOTOR_FORCE__INTERNAL
#endif

/* v of [46] (backstepping), theta_hat and x_c after one sample from (t, x, x_c, theta_hat,
 * y_d): projection [4], ZOH of [24] */
/* control: (t, x[3], xc[0], theta_hat[4], yd[4]) -> (u, theta_next[4], xc_next[0]) */
DCARC_LINEAR_MOTOR_FORCE__INTERNAL
void dcarc_linear_motor_force__k_control(const dcarc_real *t, const dcarc_real *x,
                                         const dcarc_real *xc, const dcarc_real *theta_hat,
                                         const dcarc_real *yd, dcarc_real *u,
                                         dcarc_real *theta_next, dcarc_real *xc_next);

/* x_c(0) of [27] */
/* xc0: (x0[3], yd0[4]) -> (xc0[0]) */
DCARC_LINEAR_MOTOR_FORCE__INTERNAL
void dcarc_linear_motor_force__k_xc0(const dcarc_real *x0, const dcarc_real *yd0, dcarc_real *xc0);

/* y_d(t) and its derivatives */
/* reference: (t) -> (yd[4]) */
DCARC_LINEAR_MOTOR_FORCE__INTERNAL
void dcarc_linear_motor_force__k_reference(const dcarc_real *t, dcarc_real *yd);

#ifdef DCARC_DIAG
/* as control, with the diagnostic outputs of the law (DCARC_DIAG builds) */
/* control_diag: (t, x[3], xc[0], theta_hat[4], yd[4]) -> (u, theta_next[4], xc_next[0], tau[4],
 * xi, x_xi, z_u, alpha, alpha_a, alpha_s, alpha_s2, k_s1, k_su, k_su_required, h_u,
 * gain_total_u, dalpha_dxi, dalpha_dxxi, dalpha_dt, v_a, v_s1, v_s2, v_s3, phi_alpha[4],
 * phi_d[4], phi_ud[4]) */
DCARC_LINEAR_MOTOR_FORCE__INTERNAL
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
                                              dcarc_real *phi_d, dcarc_real *phi_ud);
#endif

#endif /* DCARC_LINEAR_MOTOR_FORCE__KERNEL_H */
