/* generated from templates/dcarc.h.j2 by dcarc-gen 0.1.0, spec sha256 a5058fcbb130b2a0ab46f6bdeaf14b34be929203a12366839ead72492e7c1132; do not edit */
#ifndef DCARC_LINEAR_MOTOR_FORCE_H
#define DCARC_LINEAR_MOTOR_FORCE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* dcarc_real is double in this build (--precision double). Headers of several
 * controllers can be included together when they share the precision. */
#if defined(DCARC_REAL_IS_FLOAT)
#error "dcarc_real is already defined as another type by a controller of the other precision"
#endif
#ifndef DCARC_REAL_IS_DOUBLE
#define DCARC_REAL_IS_DOUBLE 1
typedef double dcarc_real;
#endif

#define DCARC_LINEAR_MOTOR_FORCE_NX 3  /* measured inputs: x1, x2, u */
#define DCARC_LINEAR_MOTOR_FORCE_NYD 4  /* reference derivatives y_d .. y_d^(3) */
#define DCARC_LINEAR_MOTOR_FORCE_NP 4  /* parameters: b, fc, d, r */
#define DCARC_LINEAR_MOTOR_FORCE_NC 0  /* compensator states */
#define DCARC_LINEAR_MOTOR_FORCE_SAMPLE_TIME 0.0001  /* seconds */

/* Status codes returned by init, step. On any error the state
 * is left unchanged (bit for bit) and *u is set to DCARC_LINEAR_MOTOR_FORCE_SAFE_U. */
#define DCARC_LINEAR_MOTOR_FORCE_OK 0
#define DCARC_LINEAR_MOTOR_FORCE_ERR_NULL 1     /* a NULL pointer argument */
#define DCARC_LINEAR_MOTOR_FORCE_ERR_INPUT 2    /* NaN or +-Inf in t, x or yd */
#define DCARC_LINEAR_MOTOR_FORCE_ERR_NUMERIC 3  /* the law produced a non-finite u, theta_hat or xc */
#define DCARC_LINEAR_MOTOR_FORCE_ERR_RANGE 4    /* step_k: k outside the table */
#define DCARC_LINEAR_MOTOR_FORCE_ERR_IMPLAUSIBLE 5  /* x or yd far outside the operating domain: a sensor
                                           * fault (see the README's plausibility limits) */
#define DCARC_LINEAR_MOTOR_FORCE_SAFE_U 0.0

/* Which design this is: the SHA-256 of the spec it was generated from. */
#define DCARC_LINEAR_MOTOR_FORCE_SPEC_SHA256 "a5058fcbb130b2a0ab46f6bdeaf14b34be929203a12366839ead72492e7c1132"
#define DCARC_LINEAR_MOTOR_FORCE_TOOL_VERSION "dcarc-gen 0.1.0"

/* All controller memory: no malloc, no globals; instances are independent. */
typedef struct {
    dcarc_real theta_hat[4];  /* parameter estimates, always inside [theta_min, theta_max] */
    dcarc_real xc[1];  /* compensator state x_c (unused: n_c = 0) */
    unsigned long steps;  /* successful steps since init */
} dcarc_linear_motor_force_state;

/* theta_hat <- initial estimate, x_c <- x_c(0) of [27] (so that xi(0) = 0). */
int dcarc_linear_motor_force_init(dcarc_linear_motor_force_state *s, const dcarc_real x0[], const dcarc_real yd0[]);

/* One sample: *u = v from (t, x, yd), then theta_hat += T*Gamma*tau clamped to the box and
 * x_c advanced by its exact zero-order-hold discretisation. */
int dcarc_linear_motor_force_step(dcarc_linear_motor_force_state *s, dcarc_real t, const dcarc_real x[],
                     const dcarc_real yd[], dcarc_real *u);

/* yd[0..NYD-1] = y_d(t), y_d'(t), ... from the spec's reference. */
void dcarc_linear_motor_force_reference(dcarc_real t, dcarc_real yd[]);

/* sizeof(dcarc_linear_motor_force_state), for bindings that allocate it themselves. */
size_t dcarc_linear_motor_force_state_size(void);

#ifdef __cplusplus
}
#endif

#endif /* DCARC_LINEAR_MOTOR_FORCE_H */
