/* generated from templates/dcarc.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 a26420d475b575693adf5336ccd71185f7e11836f7cdba168f7dd387071d6cc4 */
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

/* Array lengths: the comments below write x[NX] for an array of DCARC_LINEAR_MOTOR_FORCE_NX
 * values, and likewise NYD and NP. */
/* NX: the measured inputs x = (x1, x2, u) */
#define DCARC_LINEAR_MOTOR_FORCE_NX 3
/* NYD: the reference and its derivatives yd = (y_d, .., y_d^(3)) */
#define DCARC_LINEAR_MOTOR_FORCE_NYD 4
/* NP: the parameter estimates theta_hat = (b, fc, d, r) */
#define DCARC_LINEAR_MOTOR_FORCE_NP 4
/* NC: the compensator states x_c */
#define DCARC_LINEAR_MOTOR_FORCE_NC 0
/* the sample time T [s] */
#define DCARC_LINEAR_MOTOR_FORCE_SAMPLE_TIME 0.0001

/* Status codes returned by init, step. On any error the state is left unchanged (bit for bit)
 * and *u is set to DCARC_LINEAR_MOTOR_FORCE_SAFE_U. */
#define DCARC_LINEAR_MOTOR_FORCE_OK 0  /* success */
#define DCARC_LINEAR_MOTOR_FORCE_ERR_NULL 1  /* a NULL pointer argument */
#define DCARC_LINEAR_MOTOR_FORCE_ERR_INPUT 2  /* NaN or +-Inf in t, x or yd */
/* the law produced a non-finite u, theta_hat or x_c */
#define DCARC_LINEAR_MOTOR_FORCE_ERR_NUMERIC 3
#define DCARC_LINEAR_MOTOR_FORCE_ERR_RANGE 4  /* step_k: k outside the table */
/* x or yd outside the plausibility limits of the README: a sensor fault */
#define DCARC_LINEAR_MOTOR_FORCE_ERR_IMPLAUSIBLE 5
#define DCARC_LINEAR_MOTOR_FORCE_SAFE_U 0.0  /* *u after any error */

/* Which design this is: the SHA-256 of the spec it was generated from. */
#define DCARC_LINEAR_MOTOR_FORCE_SPEC_SHA256 \
    "a26420d475b575693adf5336ccd71185f7e11836f7cdba168f7dd387071d6cc4"
#define DCARC_LINEAR_MOTOR_FORCE_TOOL_VERSION "dcarc-gen 0.1.0"

/* All controller memory: no malloc, no globals; instances are independent. */
typedef struct {
    dcarc_real theta_hat[4];  /* parameter estimates, always in [theta_min, theta_max] */
    dcarc_real xc[1];  /* compensator state x_c (unused: n_c = 0) */
    unsigned long steps;  /* successful steps since init */
} dcarc_linear_motor_force_state;

/* Initialise: theta_hat <- its initial estimate, x_c <- x_c(0) of [27] (so that xi(0) = 0).
 *   s         out: the state
 *   x0[NX]    the first measurement of x
 *   yd0[NYD]  the reference and its derivatives at t = 0
 * Returns DCARC_LINEAR_MOTOR_FORCE_OK, DCARC_LINEAR_MOTOR_FORCE_ERR_NULL,
 * DCARC_LINEAR_MOTOR_FORCE_ERR_INPUT, DCARC_LINEAR_MOTOR_FORCE_ERR_NUMERIC. */
int dcarc_linear_motor_force_init(dcarc_linear_motor_force_state *s, const dcarc_real x0[],
                                  const dcarc_real yd0[]);

/* One sample: *u = v from (t, x, yd), then theta_hat += T*Gamma*tau clamped to the box and x_c
 * advanced by its exact zero-order-hold discretisation.
 *   s        in/out: the state, from init
 *   t        the time of the sample [s]
 *   x[NX]    the measured x
 *   yd[NYD]  the reference and its derivatives at t (see reference)
 *   u        out: the control; DCARC_LINEAR_MOTOR_FORCE_SAFE_U on any error
 * Returns DCARC_LINEAR_MOTOR_FORCE_OK, DCARC_LINEAR_MOTOR_FORCE_ERR_NULL,
 * DCARC_LINEAR_MOTOR_FORCE_ERR_INPUT, DCARC_LINEAR_MOTOR_FORCE_ERR_NUMERIC,
 * DCARC_LINEAR_MOTOR_FORCE_ERR_IMPLAUSIBLE. */
int dcarc_linear_motor_force_step(dcarc_linear_motor_force_state *s, dcarc_real t,
                                  const dcarc_real x[], const dcarc_real yd[], dcarc_real *u);

/* The spec's reference and its derivatives at t (nothing is written when yd is NULL).
 *   t        the time [s]
 *   yd[NYD]  out: y_d(t), y_d'(t), .. */
void dcarc_linear_motor_force_reference(dcarc_real t, dcarc_real yd[]);

/* sizeof(dcarc_linear_motor_force_state), for bindings that allocate it themselves. */
size_t dcarc_linear_motor_force_state_size(void);

#ifdef __cplusplus
}
#endif

#endif /* DCARC_LINEAR_MOTOR_FORCE_H */
