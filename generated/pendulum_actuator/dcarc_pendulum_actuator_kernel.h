/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0, spec sha256 fca426a48ad9c7f66c761a42f4ebaea8c5ac5eb3084e879954f0a7e816b1deed; do not edit */
#ifndef DCARC_PENDULUM_ACTUATOR_KERNEL_H
#define DCARC_PENDULUM_ACTUATOR_KERNEL_H

/* Internal: the control law printed from CasADi's instruction list. Not part of the API. */
#include "dcarc_pendulum_actuator.h"

void dcarc_pendulum_actuator_kernel_control(const double *t, const double *x, const double *xc, const double *theta_hat, const double *yd, double *u, double *theta_next, double *xc_next);
void dcarc_pendulum_actuator_kernel_xc0(const double *x0, const double *yd0, double *xc0);
void dcarc_pendulum_actuator_kernel_reference(const double *t, double *yd);

#endif /* DCARC_PENDULUM_ACTUATOR_KERNEL_H */
