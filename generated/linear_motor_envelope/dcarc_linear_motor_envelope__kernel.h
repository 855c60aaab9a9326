/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 af164681d5c7edb583b9163a7721ae54cef08c355e3687c0bb5e18d63c12c56a */
#ifndef DCARC_LINEAR_MOTOR_ENVELOPE__KERNEL_H
#define DCARC_LINEAR_MOTOR_ENVELOPE__KERNEL_H

/* Internal: the control law printed from CasADi's instruction list, for
 * dcarc_linear_motor_envelope.c. Not part of the API: every symbol here is named
 * dcarc_linear_motor_envelope__k_* (two underscores, so that no other controller's names can
 * collide with them) and hidden from a shared library's exports where the compiler supports it. */
#include "dcarc_linear_motor_envelope.h"

#if defined(__GNUC__) && !defined(_WIN32) && !defined(__CYGWIN__)
#define DCARC_LINEAR_MOTOR_ENVELOPE__INTERNAL __attribute__((visibility("hidden")))
#else
#define DCARC_LINEAR_MOTOR_ENVELOPE__INTERNAL
#endif

/* u of [33], theta_hat and x_c after one sample from (t, x, x_c, theta_hat, y_d): projection
 * [4], ZOH of [24] */
/* control: (t, x[2], xc[0], theta_hat[3], yd[3]) -> (u, theta_next[3], xc_next[0]) */
DCARC_LINEAR_MOTOR_ENVELOPE__INTERNAL
void dcarc_linear_motor_envelope__k_control(const dcarc_real *t, const dcarc_real *x,
                                            const dcarc_real *xc, const dcarc_real *theta_hat,
                                            const dcarc_real *yd, dcarc_real *u,
                                            dcarc_real *theta_next, dcarc_real *xc_next);

/* x_c(0) of [27] */
/* xc0: (x0[2], yd0[3]) -> (xc0[0]) */
DCARC_LINEAR_MOTOR_ENVELOPE__INTERNAL
void dcarc_linear_motor_envelope__k_xc0(const dcarc_real *x0, const dcarc_real *yd0,
                                        dcarc_real *xc0);

#ifdef DCARC_DIAG
/* as control, with the diagnostic outputs of the law (DCARC_DIAG builds) */
/* control_diag: (t, x[2], xc[0], theta_hat[3], yd[3]) -> (u, theta_next[3], xc_next[0], tau[3],
 * xi, x_xi, alpha_a, alpha_s1, alpha_s2, k_s1, k_s1_required, h, gain_total, phi_d[3],
 * phi_x[3]) */
DCARC_LINEAR_MOTOR_ENVELOPE__INTERNAL
void dcarc_linear_motor_envelope__k_control_diag(const dcarc_real *t, const dcarc_real *x,
                                                 const dcarc_real *xc,
                                                 const dcarc_real *theta_hat,
                                                 const dcarc_real *yd, dcarc_real *u,
                                                 dcarc_real *theta_next, dcarc_real *xc_next,
                                                 dcarc_real *tau, dcarc_real *xi,
                                                 dcarc_real *x_xi, dcarc_real *alpha_a,
                                                 dcarc_real *alpha_s1, dcarc_real *alpha_s2,
                                                 dcarc_real *k_s1, dcarc_real *k_s1_required,
                                                 dcarc_real *h, dcarc_real *gain_total,
                                                 dcarc_real *phi_d, dcarc_real *phi_x);
#endif

#endif /* DCARC_LINEAR_MOTOR_ENVELOPE__KERNEL_H */
