/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0, spec sha256 a5058fcbb130b2a0ab46f6bdeaf14b34be929203a12366839ead72492e7c1132; do not edit */
#ifndef DCARC_LINEAR_MOTOR_FORCE_KERNEL_H
#define DCARC_LINEAR_MOTOR_FORCE_KERNEL_H

/* Internal: the control law printed from CasADi's instruction list. Not part of the API. */
#include "dcarc_linear_motor_force.h"

void dcarc_linear_motor_force_kernel_control(const double *t, const double *x, const double *xc, const double *theta_hat, const double *yd, double *u, double *theta_next, double *xc_next);
void dcarc_linear_motor_force_kernel_xc0(const double *x0, const double *yd0, double *xc0);
void dcarc_linear_motor_force_kernel_reference(const double *t, double *yd);

#endif /* DCARC_LINEAR_MOTOR_FORCE_KERNEL_H */
