/* generated from templates/dcarc.c.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 f7c5c17915860109733bcdbced93dd5e0c31b20b0b50000b067667ff43074891 */
#include <math.h>
#ifdef DCARC_DIAG
#include <string.h>
#endif

#include "dcarc_pendulum_actuator.h"
#include "dcarc_pendulum_actuator__kernel.h"

/* File-local (static) helpers and constants: no symbol of this file but the API is external.
 * Each table of constants lives in the one function that reads it (MISRA C:2012 8.9). */

/* The value init writes into s->magic (from the spec's SHA-256: a state of another
 * controller, or of another version of this one, is not valid here). */
#define DCARC_PENDULUM_ACTUATOR__MAGIC 0xF7C5C179u

/* 1 when x (and yd, unless NULL) lie within the plausibility limits */
static int dcarc_plausible(const dcarc_real x[], const dcarc_real yd[])
{
    /* Plausibility limits: the operating domain widened by 10 times its width (x),
     * and 10 times the largest |y_d^(k)| over the time window plus 1 (yd); beyond
     * them a measurement is a sensor fault. */
    static const dcarc_real dcarc_x_lo[DCARC_PENDULUM_ACTUATOR_NX] = { -12.6, -16.8, -420.0 };
    static const dcarc_real dcarc_x_hi[DCARC_PENDULUM_ACTUATOR_NX] = { 12.6, 16.8, 420.0 };
    static const dcarc_real dcarc_yd_abs[DCARC_PENDULUM_ACTUATOR_NYD] = { 5.000000000000001,
        6.300000000000002, 9.290000000000001, 16.167 };
    int i;
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NX; ++i) {
        if ((x[i] < dcarc_x_lo[i]) || (x[i] > dcarc_x_hi[i])) {
            return 0;
        }
    }
    if (yd != NULL) {
        for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NYD; ++i) {
            if (fabs(yd[i]) > dcarc_yd_abs[i]) {
                return 0;
            }
        }
    }
    return 1;
}

/* 1 when x moved at most samples * dcarc_dx_max from the last accepted x */
static int dcarc_rate_ok(const dcarc_pendulum_actuator_state *s, const dcarc_real x[],
                         dcarc_real samples)
{
    /* Rate plausibility: the largest change of each measured state in one sample that the
     * plant allows (limits.sensor_rate_margin times T times its largest rate over the
     * domain; 0: not checked). A measurement further than samples * this from the last
     * accepted one is a sensor glitch (ERR_IMPLAUSIBLE, state unchanged); since the
     * allowance grows with the samples elapsed, a real jump of the sensor is accepted after
     * at most (plausibility window width) / (this) samples. */
    static const dcarc_real dcarc_dx_max[DCARC_PENDULUM_ACTUATOR_NX] = { 0.0008,
        0.028969637100925538, 0.0 };
    dcarc_real n = samples;
    int i;
    if (!(n >= 1.0)) {
        n = 1.0;
    }
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NX; ++i) {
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
    static const dcarc_real dcarc_dom_lo[DCARC_PENDULUM_ACTUATOR_NX] = { -0.6, -0.8, -20.0 };
    static const dcarc_real dcarc_dom_hi[DCARC_PENDULUM_ACTUATOR_NX] = { 0.6, 0.8, 20.0 };
    int i;
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NX; ++i) {
        if ((x[i] < dcarc_dom_lo[i]) || (x[i] > dcarc_dom_hi[i])) {
            return DCARC_PENDULUM_ACTUATOR_FLAG_OUT_OF_DOMAIN;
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

size_t dcarc_pendulum_actuator_state_size(void)
{
    return sizeof(dcarc_pendulum_actuator_state);
}

int dcarc_pendulum_actuator_init(dcarc_pendulum_actuator_state *s, const dcarc_real x0[],
                                 const dcarc_real yd0[])
{
    static const dcarc_real dcarc_theta0[DCARC_PENDULUM_ACTUATOR_NP] = { 10.0, 0.3, 25.0, 0.0 };
    dcarc_real xc0[1];
    int i;
    if ((s == NULL) || (x0 == NULL) || (yd0 == NULL)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_NULL;
    }
    if (!dcarc_finite(x0, DCARC_PENDULUM_ACTUATOR_NX) ||
        !dcarc_finite(yd0, DCARC_PENDULUM_ACTUATOR_NYD)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_INPUT;
    }
    if (!dcarc_plausible(x0, yd0)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_IMPLAUSIBLE;
    }
    xc0[0] = 0.0;
    dcarc_pendulum_actuator__k_xc0(x0, yd0, xc0);
    if (!dcarc_finite(xc0, DCARC_PENDULUM_ACTUATOR_NC)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_NUMERIC;
    }
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NP; ++i) {
        s->theta_hat[i] = dcarc_theta0[i];
    }
    for (i = 0; i < 1; ++i) {
        s->xc[i] = xc0[i];
    }
    s->u_last = DCARC_PENDULUM_ACTUATOR_SAFE_U;
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NX; ++i) {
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
    s->magic = DCARC_PENDULUM_ACTUATOR__MAGIC;
    return DCARC_PENDULUM_ACTUATOR_OK;
}

/* The end of step and step_k: the new values into *s and *u when all are finite. */
static int dcarc_commit(dcarc_pendulum_actuator_state *s, dcarc_real u_new,
                        const dcarc_real th_new[], const dcarc_real xc_new[], uint32_t flags,
                        const dcarc_real x[], dcarc_real t, uint64_t k, uint32_t api,
                        dcarc_real *u)
{
    int i;
    if (!isfinite(u_new) ||
        !dcarc_finite(th_new, DCARC_PENDULUM_ACTUATOR_NP) ||
        !dcarc_finite(xc_new, DCARC_PENDULUM_ACTUATOR_NC)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_NUMERIC;
    }
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NP; ++i) {
        s->theta_hat[i] = th_new[i];
    }
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NC; ++i) {
        s->xc[i] = xc_new[i];
    }
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NX; ++i) {
        s->x_last[i] = x[i];
    }
    s->t_last = t;
    s->k_last = k;
    s->last_api = api;
    s->u_last = u_new;
    s->flags = flags;
    s->flags_seen |= flags;
    s->steps += 1UL;
    *u = u_new;
    return DCARC_PENDULUM_ACTUATOR_OK;
}

int dcarc_pendulum_actuator_step(dcarc_pendulum_actuator_state *s, dcarc_real t,
                                 const dcarc_real x[], const dcarc_real yd[], dcarc_real *u)
{
    dcarc_real u_new = 0.0;
    dcarc_real th_new[DCARC_PENDULUM_ACTUATOR_NP];
    dcarc_real xc_new[1];
    uint32_t flags;
#ifdef DCARC_DIAG
    dcarc_pendulum_actuator_diag dg;
    int code;
#endif
    if (u != NULL) {
        *u = DCARC_PENDULUM_ACTUATOR_SAFE_U;
    }
    if ((s == NULL) || (x == NULL) || (yd == NULL) || (u == NULL)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_NULL;
    }
    if (s->magic != DCARC_PENDULUM_ACTUATOR__MAGIC) {
        return DCARC_PENDULUM_ACTUATOR_ERR_UNINIT;
    }
    if (!isfinite(t) ||
        !dcarc_finite(x, DCARC_PENDULUM_ACTUATOR_NX) ||
        !dcarc_finite(yd, DCARC_PENDULUM_ACTUATOR_NYD)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_INPUT;
    }
    if (!dcarc_plausible(x, yd) ||
        ((s->last_api == 1u) &&
         !dcarc_rate_ok(s, x, fabs(t - s->t_last) /
                              DCARC_PENDULUM_ACTUATOR_SAMPLE_TIME))) {
        return DCARC_PENDULUM_ACTUATOR_ERR_IMPLAUSIBLE;
    }
    flags = dcarc_domain_flags(x);
    /* the time window the guarantee covers, half a sample wider on each side */
    if ((t < -5e-05) || (t > 10.00005)) {
        flags |= DCARC_PENDULUM_ACTUATOR_FLAG_OUT_OF_TIME;
    }
    xc_new[0] = 0.0;
#ifdef DCARC_DIAG
    dcarc_pendulum_actuator__k_control_diag(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new,
                                            dg.tau, &dg.xi, &dg.x_xi, &dg.z_u, &dg.alpha,
                                            &dg.alpha_a, &dg.alpha_s, &dg.alpha_s2, &dg.k_s1,
                                            &dg.k_su, &dg.k_su_required, &dg.h_u, &dg.gain_total_u,
                                            &dg.dalpha_dxi, &dg.dalpha_dxxi, &dg.dalpha_dt,
                                            &dg.v_a, &dg.v_s1, &dg.v_s2, &dg.v_s3, dg.phi_alpha,
                                            dg.phi_d, dg.phi_ud);
#else
    dcarc_pendulum_actuator__k_control(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new);
#endif
#ifdef DCARC_DIAG
    code = dcarc_commit(s, u_new, th_new, xc_new, flags, x, t, 0u, 1u, u);
    if (code == DCARC_PENDULUM_ACTUATOR_OK) {
        s->diag = dg;
    }
    return code;
#else
    return dcarc_commit(s, u_new, th_new, xc_new, flags, x, t, 0u, 1u, u);
#endif
}

int dcarc_pendulum_actuator_step_k(dcarc_pendulum_actuator_state *s, uint64_t k,
                                   const dcarc_real x[], dcarc_real *u)
{
    dcarc_real t;
    dcarc_real yd[DCARC_PENDULUM_ACTUATOR_NYD];
    dcarc_real u_new = 0.0;
    dcarc_real th_new[DCARC_PENDULUM_ACTUATOR_NP];
    dcarc_real xc_new[1];
    uint32_t flags;
#ifdef DCARC_DIAG
    dcarc_pendulum_actuator_diag dg;
    int code;
#endif
    if (u != NULL) {
        *u = DCARC_PENDULUM_ACTUATOR_SAFE_U;
    }
    if ((s == NULL) || (x == NULL) || (u == NULL)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_NULL;
    }
    if (s->magic != DCARC_PENDULUM_ACTUATOR__MAGIC) {
        return DCARC_PENDULUM_ACTUATOR_ERR_UNINIT;
    }
    /* outside the time window the guarantee covers */
    if (k > DCARC_PENDULUM_ACTUATOR_K_LAST) {
        return DCARC_PENDULUM_ACTUATOR_ERR_RANGE;
    }
    if (!dcarc_finite(x, DCARC_PENDULUM_ACTUATOR_NX)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_INPUT;
    }
    if (!dcarc_plausible(x, NULL) ||
        ((s->last_api == 2u) &&
         !dcarc_rate_ok(s, x, (dcarc_real)((k >= s->k_last) ? (k - s->k_last)
                                                             : (s->k_last - k))))) {
        return DCARC_PENDULUM_ACTUATOR_ERR_IMPLAUSIBLE;
    }
    flags = dcarc_domain_flags(x);
    t = (dcarc_real)k * DCARC_PENDULUM_ACTUATOR_SAMPLE_TIME;
    dcarc_pendulum_actuator__k_reference(&t, yd);
    xc_new[0] = 0.0;
#ifdef DCARC_DIAG
    dcarc_pendulum_actuator__k_control_diag(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new,
                                            dg.tau, &dg.xi, &dg.x_xi, &dg.z_u, &dg.alpha,
                                            &dg.alpha_a, &dg.alpha_s, &dg.alpha_s2, &dg.k_s1,
                                            &dg.k_su, &dg.k_su_required, &dg.h_u, &dg.gain_total_u,
                                            &dg.dalpha_dxi, &dg.dalpha_dxxi, &dg.dalpha_dt,
                                            &dg.v_a, &dg.v_s1, &dg.v_s2, &dg.v_s3, dg.phi_alpha,
                                            dg.phi_d, dg.phi_ud);
#else
    dcarc_pendulum_actuator__k_control(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new);
#endif
#ifdef DCARC_DIAG
    code = dcarc_commit(s, u_new, th_new, xc_new, flags, x, t, k, 2u, u);
    if (code == DCARC_PENDULUM_ACTUATOR_OK) {
        s->diag = dg;
    }
    return code;
#else
    return dcarc_commit(s, u_new, th_new, xc_new, flags, x, t, k, 2u, u);
#endif
}

void dcarc_pendulum_actuator_reference(dcarc_real t, dcarc_real yd[])
{
    if (yd != NULL) {
        dcarc_pendulum_actuator__k_reference(&t, yd);
    }
}

int dcarc_pendulum_actuator_out_of_domain(const dcarc_pendulum_actuator_state *s)
{
    uint32_t mask = DCARC_PENDULUM_ACTUATOR_FLAG_OUT_OF_DOMAIN;
    mask |= DCARC_PENDULUM_ACTUATOR_FLAG_OUT_OF_TIME;
    if ((s == NULL) || (s->magic != DCARC_PENDULUM_ACTUATOR__MAGIC)) {
        return 0;
    }
    return (s->flags & mask) != 0u;
}
