/* generated from templates/dcarc.c.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 c6365a38e7053fb8255fd4bc41f4033d04c135a14b0f9d095ada2d064a7e2a83 */
#include <math.h>
#ifdef DCARC_DIAG
#include <string.h>
#endif

#include "dcarc_linear_motor_mass.h"
#include "dcarc_linear_motor_mass__kernel.h"

/* File-local (static) helpers and constants: no symbol of this file but the API is external.
 * Each table of constants lives in the one function that reads it (MISRA C:2012 8.9). */

/* The value init writes into s->magic (from the spec's SHA-256: a state of another
 * controller, or of another version of this one, is not valid here). */
#define DCARC_LINEAR_MOTOR_MASS__MAGIC 0xC6365A38u

/* 1 when x (and yd, unless NULL) lie within the plausibility limits */
static int dcarc_plausible(const dcarc_real x[], const dcarc_real yd[])
{
    /* Plausibility limits: the operating domain widened by 10 times its width (x),
     * and 10 times the largest |y_d^(k)| over the time window plus 1 (yd); beyond
     * them a measurement is a sensor fault. */
    static const dcarc_real dcarc_x_lo[DCARC_LINEAR_MOTOR_MASS_NX] = { -2.42, -31.5 };
    static const dcarc_real dcarc_x_hi[DCARC_LINEAR_MOTOR_MASS_NX] = { 2.62, 31.5 };
    static const dcarc_real dcarc_yd_abs[DCARC_LINEAR_MOTOR_MASS_NYD] = { 3.0000000000000004,
        13.566370614359174, 158.91367041742976 };
    int i;
    for (i = 0; i < DCARC_LINEAR_MOTOR_MASS_NX; ++i) {
        if ((x[i] < dcarc_x_lo[i]) || (x[i] > dcarc_x_hi[i])) {
            return 0;
        }
    }
    if (yd != NULL) {
        for (i = 0; i < DCARC_LINEAR_MOTOR_MASS_NYD; ++i) {
            if (fabs(yd[i]) > dcarc_yd_abs[i]) {
                return 0;
            }
        }
    }
    return 1;
}

/* 1 when x moved at most samples * dcarc_dx_max from the last accepted x */
static int dcarc_rate_ok(const dcarc_linear_motor_mass_state *s, const dcarc_real x[],
                         dcarc_real samples)
{
    /* Rate plausibility: the largest change of each measured state in one sample that the
     * plant allows (limits.sensor_rate_margin times T times its largest rate over the
     * domain; 0: not checked). A measurement further than samples * this from the last
     * accepted one is a sensor glitch (ERR_IMPLAUSIBLE, state unchanged); since the
     * allowance grows with the samples elapsed, a real jump of the sensor is accepted after
     * at most (plausibility window width) / (this) samples. */
    static const dcarc_real dcarc_dx_max[DCARC_LINEAR_MOTOR_MASS_NX] = { 0.0075, 0.0 };
    dcarc_real n = samples;
    int i;
    if (!(n >= 1.0)) {
        n = 1.0;
    }
    for (i = 0; i < DCARC_LINEAR_MOTOR_MASS_NX; ++i) {
        if ((dcarc_dx_max[i] > 0.0) &&
            (fabs(x[i] - s->x_last[i]) > (n * dcarc_dx_max[i]))) {
            return 0;
        }
    }
    return 1;
}

/* FLAG_OUT_OF_DOMAIN when x lies outside the operating domain, else 0 */
static uint32_t dcarc_domain_flags(const dcarc_real x[])
{
    /* The operating domain of the spec, where the guarantee holds (FLAG_OUT_OF_DOMAIN
     * outside). */
    static const dcarc_real dcarc_dom_lo[DCARC_LINEAR_MOTOR_MASS_NX] = { -0.02, -1.5 };
    static const dcarc_real dcarc_dom_hi[DCARC_LINEAR_MOTOR_MASS_NX] = { 0.22, 1.5 };
    int i;
    for (i = 0; i < DCARC_LINEAR_MOTOR_MASS_NX; ++i) {
        if ((x[i] < dcarc_dom_lo[i]) || (x[i] > dcarc_dom_hi[i])) {
            return DCARC_LINEAR_MOTOR_MASS_FLAG_OUT_OF_DOMAIN;
        }
    }
    return 0u;
}

/* 1 when v[0..count-1] are all finite */
static int dcarc_finite(const dcarc_real *v, int count)
{
    int i;
    for (i = 0; i < count; ++i) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

size_t dcarc_linear_motor_mass_state_size(void)
{
    return sizeof(dcarc_linear_motor_mass_state);
}

int dcarc_linear_motor_mass_init(dcarc_linear_motor_mass_state *s, const dcarc_real x0[],
                                 const dcarc_real yd0[])
{
    static const dcarc_real dcarc_theta0[DCARC_LINEAR_MOTOR_MASS_NP] = { 0.05500000000000001,
        0.22499999999999998, 0.125, 0.0, 0.0, 0.0 };
    dcarc_real xc0[1];
    int i;
    if ((s == NULL) || (x0 == NULL) || (yd0 == NULL)) {
        return DCARC_LINEAR_MOTOR_MASS_ERR_NULL;
    }
    if (!dcarc_finite(x0, DCARC_LINEAR_MOTOR_MASS_NX) ||
        !dcarc_finite(yd0, DCARC_LINEAR_MOTOR_MASS_NYD)) {
        return DCARC_LINEAR_MOTOR_MASS_ERR_INPUT;
    }
    if (!dcarc_plausible(x0, yd0)) {
        return DCARC_LINEAR_MOTOR_MASS_ERR_IMPLAUSIBLE;
    }
    xc0[0] = 0.0;
    dcarc_linear_motor_mass__k_xc0(x0, yd0, xc0);
    if (!dcarc_finite(xc0, DCARC_LINEAR_MOTOR_MASS_NC)) {
        return DCARC_LINEAR_MOTOR_MASS_ERR_NUMERIC;
    }
    for (i = 0; i < DCARC_LINEAR_MOTOR_MASS_NP; ++i) {
        s->theta_hat[i] = dcarc_theta0[i];
    }
    for (i = 0; i < 1; ++i) {
        s->xc[i] = xc0[i];
    }
    s->u_last = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
    for (i = 0; i < DCARC_LINEAR_MOTOR_MASS_NX; ++i) {
        s->x_last[i] = x0[i];
    }
    s->t_last = 0.0;
    s->k_last = 0u;
    s->last_api = 0u;
    s->steps = 0UL;
    s->flags = dcarc_domain_flags(x0);
    s->flags_seen = s->flags;
#ifdef DCARC_DIAG
    (void)memset(&s->diag, 0, sizeof s->diag);
#endif
    s->magic = DCARC_LINEAR_MOTOR_MASS__MAGIC;
    return DCARC_LINEAR_MOTOR_MASS_OK;
}

/* The status of inputs that failed a range check of step or step_k: ERR_INPUT when one of
 * them is not finite (t when with_t, yd unless NULL), else ERR_IMPLAUSIBLE (the failure path
 * only; t by value, so that step's t need not live in memory) */
static int dcarc_input_status(int with_t, dcarc_real t, const dcarc_real x[],
                              const dcarc_real yd[])
{
    if ((with_t != 0) && !isfinite(t)) {
        return DCARC_LINEAR_MOTOR_MASS_ERR_INPUT;
    }
    if (!dcarc_finite(x, DCARC_LINEAR_MOTOR_MASS_NX)) {
        return DCARC_LINEAR_MOTOR_MASS_ERR_INPUT;
    }
    if ((yd != NULL) && !dcarc_finite(yd, DCARC_LINEAR_MOTOR_MASS_NYD)) {
        return DCARC_LINEAR_MOTOR_MASS_ERR_INPUT;
    }
    return DCARC_LINEAR_MOTOR_MASS_ERR_IMPLAUSIBLE;
}

/* On every error, *u holds the safe command and *s is unchanged (the documented contract);
 * the checks are ordered by status: ERR_NULL, ERR_UNINIT, ERR_RANGE, ERR_INPUT before
 * ERR_IMPLAUSIBLE, ERR_NUMERIC. After the first three (pointers, state, sample index) the
 * law is evaluated into locals, then the inputs and its result are checked: an error
 * discards the locals. */
int dcarc_linear_motor_mass_step(dcarc_linear_motor_mass_state *s, dcarc_real t,
                                 const dcarc_real x[], const dcarc_real yd[], dcarc_real *u)
{
    dcarc_real u_new;
    dcarc_real th_new[DCARC_LINEAR_MOTOR_MASS_NP];
    dcarc_real xc_new[1];
    uint32_t flags;
    int i;
#ifdef DCARC_DIAG
    dcarc_linear_motor_mass_diag dg;
#endif
    if ((s == NULL) || (x == NULL) || (yd == NULL) || (u == NULL)) {
        if (u != NULL) {
            *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
        }
        return DCARC_LINEAR_MOTOR_MASS_ERR_NULL;
    }
    if (s->magic != DCARC_LINEAR_MOTOR_MASS__MAGIC) {
        *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
        return DCARC_LINEAR_MOTOR_MASS_ERR_UNINIT;
    }
    /* the law first, on the inputs as given (an inlined kernel: every input is read where
     * the law uses it, and no checked value waits across a libm call); its results are kept
     * only when every check below passes */
#ifdef DCARC_DIAG
    dcarc_linear_motor_mass__k_control_diag(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new,
                                            dg.tau, &dg.xi, &dg.x_xi, &dg.alpha_a, &dg.alpha_s1,
                                            &dg.alpha_s2, &dg.k_s1, &dg.k_s1_required, &dg.h,
                                            &dg.gain_total, dg.phi_d, dg.phi_x);
#else
    dcarc_linear_motor_mass__k_control(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new);
#endif
    /* one range comparison per input, false for NaN, +-Inf and out of range alike (inside
     * the operating domain a value is plausible too); the failure is classified on its
     * own path */
    flags = 0u;
    if (!((((-0.02) <= x[0]) && (x[0] <= 0.22)) &&
          (fabs(x[1]) <= 1.5))) {
        if (!((((-2.42) <= x[0]) && (x[0] <= 2.62)) &&
              (fabs(x[1]) <= 31.5))) {
            *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
            return dcarc_input_status(1, t, x, yd);
        }
        flags |= DCARC_LINEAR_MOTOR_MASS_FLAG_OUT_OF_DOMAIN;
    }
    if (!((fabs(yd[0]) <= 3.0000000000000004) &&
          (fabs(yd[1]) <= 13.566370614359174) &&
          (fabs(yd[2]) <= 158.91367041742976))) {
        *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
        return dcarc_input_status(1, t, x, yd);
    }
    /* the time window the guarantee covers, half a sample wider on each side: one
     * comparison, |t - its middle| <= its half width (false outside it, or not finite) */
    if (!(fabs(t - 5.0) <= 5.00025)) {
        if (!isfinite(t)) {
            *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
            return DCARC_LINEAR_MOTOR_MASS_ERR_INPUT;
        }
        flags |= DCARC_LINEAR_MOTOR_MASS_FLAG_OUT_OF_TIME;
    }
    /* rate plausibility: within one sample's allowance of the last accepted x (the happy
     * path: one comparison per rate-checked state), else, when the last accepted call was
     * of this kind, the full check over the samples elapsed (at least one) */
    if (!(fabs(x[0] - s->x_last[0]) <= 0.0075) &&
        (s->last_api == 1u) &&
        !dcarc_rate_ok(s, x, fabs(t - s->t_last) /
                             DCARC_LINEAR_MOTOR_MASS_SAMPLE_TIME)) {
        *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
        return DCARC_LINEAR_MOTOR_MASS_ERR_IMPLAUSIBLE;
    }
    /* the new values into *s and *u; finite without a check: theta_hat_next by the projection's
     * clamp, u by interval arithmetic over the law, for every input that passes the checks
     * above. x first: a store into *s could overlap x for all the compiler knows, which would
     * make it read x again */
    for (i = 0; i < DCARC_LINEAR_MOTOR_MASS_NX; ++i) {
        s->x_last[i] = x[i];
    }
    for (i = 0; i < DCARC_LINEAR_MOTOR_MASS_NP; ++i) {
        s->theta_hat[i] = th_new[i];
    }
    s->t_last = t;
    s->last_api = 1u;
    s->u_last = u_new;
    s->flags = flags;
    s->flags_seen |= flags;
    s->steps += 1UL;
#ifdef DCARC_DIAG
    s->diag = dg;
#endif
    *u = u_new;
    return DCARC_LINEAR_MOTOR_MASS_OK;
}

int dcarc_linear_motor_mass_step_k(dcarc_linear_motor_mass_state *s, uint64_t k,
                                   const dcarc_real x[], dcarc_real *u)
{
    dcarc_real t;
    dcarc_real yd[DCARC_LINEAR_MOTOR_MASS_NYD];
    dcarc_real u_new;
    dcarc_real th_new[DCARC_LINEAR_MOTOR_MASS_NP];
    dcarc_real xc_new[1];
    uint32_t flags;
    int i;
#ifdef DCARC_DIAG
    dcarc_linear_motor_mass_diag dg;
#endif
    if ((s == NULL) || (x == NULL) || (u == NULL)) {
        if (u != NULL) {
            *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
        }
        return DCARC_LINEAR_MOTOR_MASS_ERR_NULL;
    }
    if (s->magic != DCARC_LINEAR_MOTOR_MASS__MAGIC) {
        *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
        return DCARC_LINEAR_MOTOR_MASS_ERR_UNINIT;
    }
    /* outside the time window the guarantee covers */
    if (k > DCARC_LINEAR_MOTOR_MASS_K_LAST) {
        *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
        return DCARC_LINEAR_MOTOR_MASS_ERR_RANGE;
    }
    t = (dcarc_real)k * DCARC_LINEAR_MOTOR_MASS_SAMPLE_TIME;
    dcarc_linear_motor_mass__k_reference(&t, yd);
    /* the law first, on the inputs as given (an inlined kernel: every input is read where
     * the law uses it, and no checked value waits across a libm call); its results are kept
     * only when every check below passes */
#ifdef DCARC_DIAG
    dcarc_linear_motor_mass__k_control_diag(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new,
                                            dg.tau, &dg.xi, &dg.x_xi, &dg.alpha_a, &dg.alpha_s1,
                                            &dg.alpha_s2, &dg.k_s1, &dg.k_s1_required, &dg.h,
                                            &dg.gain_total, dg.phi_d, dg.phi_x);
#else
    dcarc_linear_motor_mass__k_control(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new);
#endif
    /* one range comparison per input, false for NaN, +-Inf and out of range alike (inside
     * the operating domain a value is plausible too); the failure is classified on its
     * own path */
    flags = 0u;
    if (!((((-0.02) <= x[0]) && (x[0] <= 0.22)) &&
          (fabs(x[1]) <= 1.5))) {
        if (!((((-2.42) <= x[0]) && (x[0] <= 2.62)) &&
              (fabs(x[1]) <= 31.5))) {
            *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
            return dcarc_input_status(0, t, x, NULL);
        }
        flags |= DCARC_LINEAR_MOTOR_MASS_FLAG_OUT_OF_DOMAIN;
    }
    /* rate plausibility: within one sample's allowance of the last accepted x (the happy
     * path: one comparison per rate-checked state), else, when the last accepted call was
     * of this kind, the full check over the samples elapsed (at least one) */
    if (!(fabs(x[0] - s->x_last[0]) <= 0.0075) &&
        (s->last_api == 2u) &&
        !dcarc_rate_ok(s, x, (dcarc_real)((k >= s->k_last) ? (k - s->k_last)
                                                       : (s->k_last - k)))) {
        *u = DCARC_LINEAR_MOTOR_MASS_SAFE_U;
        return DCARC_LINEAR_MOTOR_MASS_ERR_IMPLAUSIBLE;
    }
    /* the new values into *s and *u; finite without a check: theta_hat_next by the projection's
     * clamp, u by interval arithmetic over the law, for every input that passes the checks
     * above. x first: a store into *s could overlap x for all the compiler knows, which would
     * make it read x again */
    for (i = 0; i < DCARC_LINEAR_MOTOR_MASS_NX; ++i) {
        s->x_last[i] = x[i];
    }
    for (i = 0; i < DCARC_LINEAR_MOTOR_MASS_NP; ++i) {
        s->theta_hat[i] = th_new[i];
    }
    s->t_last = t;
    s->k_last = k;
    s->last_api = 2u;
    s->u_last = u_new;
    s->flags = flags;
    s->flags_seen |= flags;
    s->steps += 1UL;
#ifdef DCARC_DIAG
    s->diag = dg;
#endif
    *u = u_new;
    return DCARC_LINEAR_MOTOR_MASS_OK;
}

void dcarc_linear_motor_mass_reference(dcarc_real t, dcarc_real yd[])
{
    if (yd != NULL) {
        dcarc_linear_motor_mass__k_reference(&t, yd);
    }
}

int dcarc_linear_motor_mass_out_of_domain(const dcarc_linear_motor_mass_state *s)
{
    uint32_t mask = DCARC_LINEAR_MOTOR_MASS_FLAG_OUT_OF_DOMAIN;
    mask |= DCARC_LINEAR_MOTOR_MASS_FLAG_OUT_OF_TIME;
    if ((s == NULL) || (s->magic != DCARC_LINEAR_MOTOR_MASS__MAGIC)) {
        return 0;
    }
    return (s->flags & mask) != 0u;
}
