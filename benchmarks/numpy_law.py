"""A straightforward numpy implementation of the normal-form DCARC step (benchmark baseline).

What a user might write in Python instead of generating C: the law [33] with
the design's matrices, the regressor evaluated from the spec's expressions
(φ_i(x) = f(x, e_i) − f(x, 0), f being linear in θ), the projection and the
ZOH update of x_c. It follows the design, so the benchmark can check it
against the generated code before timing it.
"""

from __future__ import annotations

import numpy as np

from dcarc_gen.spec.expressions import evaluate_numpy, parse_expression


class NumpyLaw:
    """step(t, x, xc, theta_hat, yd) -> (u, theta_next, xc_next) for a normal-form design."""

    def __init__(self, d):
        if d.backstepping is not None or d.law == "arc":
            raise ValueError("the numpy baseline covers the normal-form DCARC/DRC law")
        if d.inertia is not None:
            raise ValueError("the numpy baseline has a unit input gain (no plant.inertia)")
        if d.spec.controller.k_s1 != "auto" or d.bounds.const is None:
            raise ValueError("the numpy baseline needs the constant auto k_s1")
        sp = d.spec
        self.d = d
        self.states = list(d.model.state_names)
        self.params = list(d.model.param_names)
        names = set(self.states) | {"t"} | set(self.params)
        if sp.plant.dynamics is not None:
            self.f = parse_expression(sp.plant.dynamics, names)
            self.regs = None
        else:
            self.f = None
            self.regs = [parse_expression(p.regressor, names) for p in sp.plant.parameters.values()]
            self.known = parse_expression(sp.plant.known or 0.0, names)
        self.delta = parse_expression(sp.plant.delta, names)
        lin = d.lin
        c = sp.controller
        self.L = lin.L_xi
        self.Cc = lin.C_c.ravel()
        self.Ac, self.Bc = lin.A_c, lin.B_c.ravel()
        self.l = lin.l
        self.BtP = (lin.B_xi.T @ lin.P_xi).ravel() if lin.m else np.zeros(0)
        n = d.n
        self.k_s1 = (c.k_xi + d.bounds.const[-1] +
                     (np.linalg.norm(d.bounds.const[:-1]) + d.bounds.const[-1]
                      * np.linalg.norm(np.r_[self.Cc, self.l])) ** 2 / (2 * lin.k0)
                     if lin.m else c.k_xi + d.bounds.const[-1])
        self.thM = d.theta_max - d.theta_min
        self.eps = c.epsilon
        self.eta = c.h_smoothing or 0.0
        self.quadratic = c.robust_term == "quadratic"
        self.TG = c.sample_time * d.adaptation.gamma
        self.Ad, self.Bd = d.loop.Ad, d.loop.Bd.ravel()
        self.n = n
        self.measured = c.known_term == "measured"

    def _env(self, t, x, theta):
        env = {"t": t}
        env.update(zip(self.states, x))
        env.update(zip(self.params, theta))
        return env

    def phi_f0(self, t, x):
        p = len(self.params)
        if self.f is not None:
            f0 = evaluate_numpy(self.f, self._env(t, x, np.zeros(p)))
            phi = np.array([evaluate_numpy(self.f, self._env(t, x, np.eye(p)[i])) - f0
                            for i in range(p)])
            return phi, f0
        env = self._env(t, x, np.zeros(p))
        return (np.array([evaluate_numpy(r, env) for r in self.regs]),
                evaluate_numpy(self.known, env))

    def step(self, t, x, xc, th, yd):
        n = self.n
        e = x - yd[:n]
        xi = self.L @ e + (self.Cc @ xc if xc.size else 0.0)
        x_xi = np.r_[xc, e[: n - 1]]
        phi_d, f0_d = self.phi_f0(t, yd[:n])
        f0 = self.phi_f0(t, x)[1] if self.measured else f0_d
        alpha_a = yd[n] - phi_d @ th - f0
        a_s1 = -self.k_s1 * xi
        if xc.size:
            a_s1 -= self.Cc @ (self.Ac @ xc + self.Bc * e[0])
        if n > 1:
            a_s1 -= self.l @ e[1:]
        if x_xi.size:
            a_s1 -= self.BtP @ x_xi
        h = self.thM @ np.sqrt(phi_d ** 2 + self.eta ** 2) + evaluate_numpy(
            self.delta, self._env(t, x, th))
        if self.quadratic:
            a_s2 = -h * h * xi / (4 * self.eps)
        else:
            a_s2 = -h * np.tanh(0.2785 * h * xi / self.eps)
        u = alpha_a + a_s1 + a_s2
        th_next = np.clip(th + self.TG * phi_d * xi, self.d.theta_min, self.d.theta_max)
        xc_next = self.Ad @ xc + self.Bd * e[0] if xc.size else xc
        return u, th_next, xc_next
