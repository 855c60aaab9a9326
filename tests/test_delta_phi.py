"""Acceptance: the auto δ_φ bound is never below the true sup found by dense sampling.

The plants are written again in numpy here; derivatives are central finite
differences, independent of the tool's sympy/interval path.
"""

import itertools

import numpy as np
import pytest
from helpers import design_of

PLANTS = [
    # (dynamics, numpy f(x, θ, t), domain per state, parameter boxes)
    ("-b*x2 - fc*tanh(x2/0.5) - d",
     lambda x, th, t: -th[0] * x[1] - th[1] * np.tanh(x[1] / 0.5) - th[2],
     [(-0.2, 0.2), (-1, 1)], [(0.5, 2), (0.1, 1), (-1, 1)]),
    ("-a*x1 - c*x1*abs(x1) - d",
     lambda x, th, t: -th[0] * x[0] - th[1] * x[0] * np.abs(x[0]) - th[2],
     [(0, 2)], [(0.2, 1), (0, 0.5), (-0.5, 0.5)]),
    ("a*sin(x1)*x2 + b*atan(3*x2) + c*exp(-x1**2)",
     lambda x, th, t: th[0] * np.sin(x[0]) * x[1] + th[1] * np.arctan(3 * x[1])
     + th[2] * np.exp(-x[0] ** 2),
     [(-2, 1), (-1.5, 2)], [(-1, 2), (0.5, 1), (-2, -1)]),
    ("a*sqrt(1 + x1**2) + b*x1*x2*x3 + c*cos(t)*x3",
     lambda x, th, t: th[0] * np.sqrt(1 + x[0] ** 2) + th[1] * x[0] * x[1] * x[2]
     + th[2] * np.cos(t) * x[2],
     [(-1, 1), (-0.5, 0.5), (-2, 2)], [(0, 1), (-1, 1), (1, 3)]),
    ("a*log(2 + x1) + b*x1**3 + c*max(x1, 0)",
     lambda x, th, t: th[0] * np.log(2 + x[0]) + th[1] * x[0] ** 3 + th[2] * np.maximum(x[0], 0),
     [(-1, 1.5)], [(0.5, 1), (-0.2, 0.3), (0, 1)]),
]


def _spec(dyn, doms, boxes):
    n = len(doms)
    states = [f"x{i + 1}" for i in range(n)]
    names = ["a", "b", "c"] if "fc" not in dyn else ["b", "fc", "d"]
    if "-a*x1 - c*x1" in dyn:
        names = ["a", "c", "d"]
    ctrl = {"sample_time": 1e-4, "k_xi": 10.0, "epsilon": 0.01, "gamma": 1.0,
            "limits": {"max_gain_T": 1e9, "warn_gain_T": 1e9}}
    if n > 1:
        ctrl["poles"] = [-5.0 - i for i in range(n - 1)]
    mid = [0.5 * (lo + hi) for lo, hi in doms]
    return {"name": "p", "plant": {"states": states, "dynamics": dyn, "parameters": {
        q: {"min": lo, "max": hi} for q, (lo, hi) in zip(names, boxes)}},
        "reference": f"{mid[0]} + 0.01*sin(t)", "domain": {
            **{s: list(dm) for s, dm in zip(states, doms)}, "t": [0, 10]},
        "controller": ctrl}


@pytest.mark.parametrize("plant", PLANTS, ids=[p[0][:24] for p in PLANTS])
def test_auto_bound_dominates_sampled_sup(plant):
    dyn, f, doms, boxes = plant
    data = _spec(dyn, doms, boxes)
    if len(doms) > 1:
        # keep the reference derivatives inside the domain
        data["reference"] = f"{0.5 * (doms[0][0] + doms[0][1])} + 0.001*sin(t)"
    d = design_of(data)
    bounds = [b.upper for b in d.bounds.auto]
    rng = np.random.default_rng(7)
    n = len(doms)
    lo = np.array([a for a, _ in doms])
    hi = np.array([b for _, b in doms])
    vertices = np.array(list(itertools.product(*boxes)))
    N = 20000
    X = rng.uniform(lo, hi, (N, n))
    TH = vertices[rng.integers(0, len(vertices), N)]
    T = rng.uniform(0, 10, N)
    h = 1e-6
    for i in range(n):
        dx = np.zeros(n)
        dx[i] = h
        Xp = np.clip(X + dx, lo, hi)
        Xm = np.clip(X - dx, lo, hi)
        g = (f(Xp.T, TH.T, T) - f(Xm.T, TH.T, T)) / (Xp[:, i] - Xm[:, i])
        sup = float(np.max(np.abs(g)))
        assert bounds[i] >= sup * (1 - 1e-5), (i, bounds[i], sup)
        # and it is a useful bound, not a wild over-estimate
        assert bounds[i] <= 1.5 * sup + 1e-9, (i, bounds[i], sup)


def test_bound_holds_as_lipschitz_inequality():
    """|φ(x)ᵀθ − φ(x_d)ᵀθ| ≤ δ_φᵀ|x − x_d| for random pairs in the domain [23]."""
    dyn, f, doms, boxes = PLANTS[2]
    d = design_of(_spec(dyn, doms, boxes))
    delta = np.array([b.upper for b in d.bounds.auto])
    rng = np.random.default_rng(8)
    lo = np.array([a for a, _ in doms])
    hi = np.array([b for _, b in doms])
    for _ in range(5000):
        x, xd = rng.uniform(lo, hi), rng.uniform(lo, hi)
        th = np.array([rng.uniform(a, b) for a, b in boxes])
        assert abs(f(x, th, 0) - f(xd, th, 0)) <= delta @ np.abs(x - xd) + 1e-12


def test_sign_friction_has_no_bound():
    from dcarc_gen.errors import SpecError

    data = _spec("-b*x2 - fc*sign(x2) - d", [(-0.2, 0.2), (-1, 1)],
                 [(0.5, 2), (0.1, 1), (-1, 1)])
    with pytest.raises(SpecError) as err:
        design_of(data)
    # δ_φ is auto (not written): the error is where the regressor is, the dynamics
    assert err.value.path == ("plant", "dynamics")
    assert "not Lipschitz in x2" in str(err.value)
