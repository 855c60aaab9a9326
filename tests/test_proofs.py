"""Claims the certificate relies on are proved over the whole box, never taken from a grid:
branch and bound against hand-known extrema, the plausibility limits against dense
sampling, and a gain condition that a grid would wrongly accept."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from helpers import EXAMPLES, IDS, base_spec, design_for, design_of

from dcarc_gen.codegen.render import plausibility_limits
from dcarc_gen.design import proofs

X, T = ca.SX.sym("x"), ca.SX.sym("t")
SYMS = [("x", X), ("t", T)]


def test_maximum_proves_refutes_and_gives_up():
    g = X * (1 - X)                       # max 1/4 at x = 1/2 on [0, 1]
    box = {"x": (0.0, 1.0)}
    assert proofs.maximum(g, SYMS, box, limit=0.2501).status == "proved"
    ref = proofs.maximum(g, SYMS, box, limit=0.24)
    assert ref.status == "refuted"
    assert abs(ref.at["x"] - 0.5) < 0.2 and ref.sampled > 0.24
    # a budget too small to decide says so, with a bound that still holds
    und = proofs.maximum(g, SYMS, box, limit=0.2501, max_boxes=3)
    assert und.status == "undecided" and und.upper >= 0.25
    m = proofs.maximum(g, SYMS, box, rtol=1e-3)
    assert 0.25 <= m.upper <= 0.25 * (1 + 2e-3) and m.sampled <= 0.25


def test_minimum_and_finite():
    box = {"x": (-1.0, 2.0)}
    m = proofs.minimum(X ** 2 - X, SYMS, box, rtol=1e-3)   # min −1/4 at x = 1/2
    assert m.upper <= -0.25 <= m.sampled
    assert proofs.finite(1 / (X + 3), SYMS, box).status == "proved"
    bad = proofs.finite(1 / X, SYMS, box, max_boxes=200)
    assert bad.status != "proved" and abs(bad.at["x"]) < 0.05


ALIASED = {"reference": "0.1*sin(4*pi*t)", "domain": {"x1": [-0.2, 0.2], "x2": [-2.0, 2.0],
                                                      "t": [0, 1000]}}


def _aliased_spec():
    spec = base_spec()
    spec["reference"] = ALIASED["reference"]
    spec["domain"] = ALIASED["domain"]
    return spec


@pytest.mark.parametrize("which", IDS + ["aliased-sine"])
def test_plausibility_limits_dominate_dense_sampling(which):
    """|y_d^(k)| limits ≥ the maxima found by sampling at 100× the old grid (2001 points)."""
    d = design_of(_aliased_spec()) if which == "aliased-sine" else \
        design_for(str(EXAMPLES[IDS.index(which)]))
    t0, t1 = d.spec.time_window()
    ts = np.linspace(t0, t1, 200_001)
    Y = np.abs(np.array(d.functions["reference"].map(ts.size)(ca.DM(ts).T), dtype=float))
    dense = Y.max(axis=1)
    assert np.all(d.reference_peaks >= dense * (1 - 1e-12)), (d.reference_peaks, dense)
    assert np.all(plausibility_limits(d).yd_abs >= dense)
    if which == "aliased-sine":   # the true peaks 0.1·(4π)^k, which a 2001-point grid misses
        exact = 0.1 * (4 * np.pi) ** np.arange(len(dense))
        assert np.all(d.reference_peaks >= exact * (1 - 1e-12))
        assert np.all(d.reference_peaks <= exact * 1.02)


def test_explicit_gain_accepted_by_the_grid_is_not_certified():
    """[34] with a state-dependent explicit δ_φ peaking between grid points: a k_s1 above
    the grid's maximum but below the true one is refuted (NOT CERTIFIED)."""
    spec = base_spec(delta_phi=["0.5", "1 + 20*exp(-((x2 - 0.0123)/0.002)**2)"])
    probe = design_of(spec)
    g = probe.gains
    assert g.condition == "by construction"
    # k_s1 just above what the grid saw, below the proved maximum
    assert g.required_upper > g.required[1] * 1.05
    spec["controller"]["k_s1"] = float(g.required[1] * 1.01)
    d = design_of(spec)
    assert d.gains.condition == "refuted"
    assert not d.certified
    assert any("NOT certified" in line for line in d.certificate)
    spec["controller"]["k_s1"] = float(g.required_upper * 1.01)
    ok = design_of(spec)
    assert ok.gains.condition == "proved"
    assert ok.certified


def test_total_gain_breakdown_adds_up_and_names_the_knob():
    """The terms add up to the sampled maximum of the total gain; with a small ε the robust
    term h²/(4ε) dominates and ε is the knob; the refusal names it and suggests tune."""
    d = design_of(base_spec(epsilon=0.001))
    g = d.gains
    assert sum(v for _, _, v in g.breakdown) == pytest.approx(g.gain_total[1], rel=1e-9)
    k_s1 = g.breakdown[0][2]
    assert k_s1 == pytest.approx(g.gain[1], rel=1e-9)          # k_s1: auto, constant
    robust = g.breakdown[1][2]
    # h²/(4ε) at the point where the total is largest: h there is at most the max of h
    assert robust <= g.h[1] ** 2 / (4 * 0.001) * (1 + 1e-9)
    assert g.dominant[1] == "epsilon"
    from dcarc_gen.errors import SpecError
    with pytest.raises(SpecError) as err:
        design_of(base_spec(epsilon=1e-6))
    msg = str(err.value)
    assert "epsilon is the knob" in msg and "dcarc-gen tune" in msg


def test_vacuous_guarantee_is_labelled():
    big = design_of(base_spec(epsilon=50.0, k_xi=1.0))
    assert big.e1_final_bound > 1.0      # the domain of x1 is [-1, 1]
    assert any(line.startswith("VACUOUS") for line in big.certificate)
    small = design_of(base_spec())
    assert small.e1_final_bound < 1.0
    assert not any(line.startswith("VACUOUS") for line in small.certificate)


def test_explicit_constant_delta_phi_is_in_the_json():
    from dcarc_gen.design.report import design_json

    d = design_of(base_spec(delta_phi=[0.5, "2.5"]))
    assert design_json(d)["delta_phi"] == [0.5, 2.5]


def test_adaptation_rate_matches_dense_sampling_and_huge_gamma_is_refused():
    """ω_a = max √(φ_dᵀΓφ_d): the proved bound is ≥ and within 5 % of dense sampling;
    Γ = 1e9 is refused at controller.gamma with the numbers; a large Γ warns."""
    spec = base_spec(gamma={"a": 40.0, "b": 10.0, "c": 1.0})
    d = design_of(spec)
    ts = np.linspace(0, 10, 100_001)
    xd, vd = 0.3 * np.sin(ts), 0.3 * np.cos(ts)      # φ = [-x2, -sin(x1), -1] on x_d
    w2 = 40.0 * vd ** 2 + 10.0 * np.sin(xd) ** 2 + 1.0
    dense = np.sqrt(w2.max())
    r = d.adaptation_rate
    assert dense <= r.omega <= dense * 1.05
    assert r.omega_T == pytest.approx(r.omega * 1e-4)
    from dcarc_gen.errors import SpecError
    with pytest.raises(SpecError) as err:
        design_of(base_spec(gamma=1e9))
    msg = str(err.value)
    assert "controller.gamma" in msg and "ω_a·T" in msg
    omega = float(msg.split("up to ")[1].split()[0])
    dense_1e9 = np.sqrt(1e9 * (vd ** 2 + np.sin(xd) ** 2 + 1.0).max())
    assert dense_1e9 <= omega <= dense_1e9 * 1.05
    warned = design_of(base_spec(gamma=3e7))   # ω_a·T ≈ 0.7: between warn and refuse
    assert any("adaptation is as fast" in w for w in warned.warnings)
