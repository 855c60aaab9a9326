"""The design report: a readable text for ``dcarc-gen check`` and its JSON form."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, SupportsFloat

import numpy as np
import numpy.typing as npt

from dcarc_gen import __version__
from dcarc_gen.design.pipeline import Design
from dcarc_gen.design.sampled_check import fastest_rate
from dcarc_gen.design.stage import GainReport

if TYPE_CHECKING:
    from dcarc_gen.design.model import SymbolicModel


def _num(v: SupportsFloat) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def _mat(a: npt.ArrayLike) -> list[float | None] | list[list[float | None]]:
    a = np.asarray(a, dtype=float)
    if a.ndim == 1:
        return [_num(v) for v in a]
    return [[_num(v) for v in row] for row in a]


def cross_gain(d: Design) -> float:
    """‖B_ξᵀ P_ξ‖, the gain on x_ξ in α_s1 [33]."""
    return float(np.linalg.norm(d.lin.BtP)) if d.lin.m else 0.0


def fastest_pole_T(d: Design) -> float:
    """max(|eig A_ξ|, k_ξ) × T."""
    return fastest_rate(d.spec, d.lin) * d.sample_time


def design_json(d: Design) -> dict[str, Any]:
    """The design as JSON-ready data (matrices as nested lists, ∞ as null)."""
    lin, g = d.lin, d.gains
    poles = sorted(lin.poles, key=lambda z: (z.real, z.imag))
    return {
        "tool": f"dcarc-gen {__version__}",
        "name": d.name,
        "law": d.law,
        "n": d.n,
        "n_c": d.n_c,
        "n_p": d.n_p,
        "parameters": d.param_names,
        "states": list(d.model.state_names),
        "theta_min": _mat(d.theta_min),
        "theta_max": _mat(d.theta_max),
        "theta0": _mat(d.theta0),
        "gamma": _mat(d.adaptation.gamma),
        "L_xi": _mat(lin.L_xi),
        "A_c": _mat(lin.A_c),
        "B_c": _mat(lin.B_c),
        "C_c": _mat(lin.C_c),
        "realisation": d.realisation,
        "compensator_scaling": _mat(lin.scaling),
        "A_xi": _mat(lin.A_xi),
        "B_xi": _mat(lin.B_xi),
        "C_xi": _mat(lin.C_xi),
        "C_e": _mat(lin.C_e),
        "Q_xi": _mat(lin.Q_xi),
        "P_xi": _mat(lin.P_xi),
        "P_xi_eigenvalues": _mat(np.linalg.eigvalsh(lin.P_xi)) if lin.m else [],
        "lambda_min_Q": _num(lin.lambda_min_Q),
        "lambda_max_P": _num(lin.lambda_max_P),
        "k0": d.lin.k0,
        "k_xi": d.spec.controller.k_xi,
        "epsilon": d.spec.controller.epsilon,
        "robust_term": d.spec.controller.robust_term,
        "lambda_V": _num(d.lambda_V),
        "final_bound": _num(d.final_bound),
        "e1_final_bound": _num(d.e1_final_bound),
        "poles": [[float(z.real), float(z.imag)] for z in poles],
        "requested_poles": [[float(z.real), float(z.imag)] for z in
                            sorted(d.requested_poles, key=lambda z: (z.real, z.imag))],
        "sample_time": d.sample_time,
        "delta_phi": None if d.bounds.const is None else _mat(d.bounds.const),
        "delta_phi_auto": None if d.bounds.auto is None else [
            {"state": b.state, "bound": b.upper, "sampled_sup": b.sampled, "boxes": b.boxes}
            for b in d.bounds.auto],
        "gains": {
            "k_s1": list(g.gain), "k_s1_required": list(g.required), "h": list(g.h),
            "total_gain_on_xi": list(g.gain_total), "cross_gain_BtP": cross_gain(d),
            "total_gain_times_T": g.gain_T, "spectral_radius_at_max_gain": g.rho_at_max,
            "spectral_radius_at_min_gain": g.rho_at_min,
            "largest_bearable_total_gain": _num(g.gain_bearable),
            "fastest_pole_times_T": fastest_pole_T(d), "grid_points": g.samples,
            "grid": g.grid, **_proved_json(g),
        },
        "adaptation_rate": {"omega_a": d.adaptation_rate.omega,
                            "omega_a_times_T": d.adaptation_rate.omega_T,
                            "dominant_parameter": d.adaptation_rate.dominant},
        "anti_windup": None if d.anti_windup is None else {
            "xc_limit": _mat(d.anti_windup.box), "xi_bound": _num(d.anti_windup.xi_bound),
            "u_bound": _num(d.anti_windup.u_bound)},
        "certified": d.certified,
        "certificate": list(d.certificate),
        "warnings": list(d.warnings),
        "u_limit": d.spec.controller.u_limit,
        "nx": d.nx,
        "nyd": d.nyd,
        "reference_envelope": None if d.model.envelope is None else
        [[float(lo), float(hi)] for lo, hi in d.model.envelope],
        "epsilon_V": d.epsilon_V,
        "backstepping": _backstepping_json(d),
        "inertia": _inertia_json(d),
    }


def _inertia_json(d: Design) -> dict[str, Any] | None:
    """θ_0 of theory §10 (null for the unit input gain of [22])."""
    i = d.inertia
    if i is None:
        return None
    return {"name": i.name, "min": i.minimum, "max": i.maximum, "nominal": i.nominal,
            "mismatch": i.mismatch, "index": 0, "K_x": _mat(i.K_x.ravel()), "K_xi": i.K_xi,
            "extra_delta_x": i.extra_delta_x, "extra_delta_xi": i.extra_delta_xi,
            "lambda_V_xi": 2.0 * d.spec.controller.k_xi / i.maximum,
            "loop_gain_divisor": i.minimum}


def _backstepping_json(d: Design) -> dict[str, Any] | None:
    b = d.backstepping
    if b is None:
        return None
    r, i = b.gains, b.info
    assert r is not None
    return {"epsilon_u": i["epsilon_u"], "g_u": i["g_u"], "d2": i["d2"], "d_xi": i["d_xi"],
            "lambda_V": b.lambda_V, "epsilon_V": b.epsilon_V,
            "delta_phi_u": None if i["delta_phi_u_auto"] is None else
            [{"with_respect_to": a.state, "bound": a.upper, "sampled": a.sampled}
             for a in i["delta_phi_u_auto"]],
            "k_su": list(r.gain), "k_su_required": list(r.required),
            "h_u": list(r.h), "total_gain_on_z_u": list(r.gain_total),
            "total_gain_times_T": r.gain_T, "spectral_radius_linearised": r.rho_at_max,
            "grid_points": r.samples, "grid": r.grid, **_proved_json(r),
            "expression_nodes": dict(i["nodes"])}


def _proved_json(g: GainReport) -> dict[str, Any]:
    """The proved upper bounds of a stage's maxima (interval branch and bound)."""
    return {"proved_max": {"required": _num(g.required_upper), "h": _num(g.h_upper),
                           "total_gain": _num(g.gain_total_upper),
                           "total_gain_times_T": _num(g.gain_T_upper)},
            "condition": g.condition, "proof_boxes": g.proof_boxes,
            "total_gain_by_term": [{"term": label, "knob": knob, "value": _num(v)}
                                   for label, knob, v in g.breakdown],
            "dominant_knob": g.dominant[1] if g.breakdown else None}


def _fmt_mat(a: npt.ArrayLike, indent: str = "    ") -> str:
    a = np.atleast_2d(np.asarray(a, dtype=float))
    if a.size == 0:
        return indent + "[] (empty)"
    rows = []
    for row in a:
        rows.append(indent + "[" + "  ".join(f"{v:12.6g}" for v in row) + " ]")
    return "\n".join(rows)


def _pole(z: complex) -> str:
    z = complex(z)
    if abs(z.imag) <= 1e-12 * max(1.0, abs(z.real)):
        return f"{z.real:.6g}"
    return f"{z.real:.6g}{z.imag:+.6g}j"


def plant_texts(model: SymbolicModel) -> tuple[dict[str, str], str]:
    """φ_i by parameter name and f_0 as text: the spec's own expressions, or f split
    into f_0 + Σ θ_i φ_i on its tree (CasADi's text when the split does not apply)."""
    from dcarc_gen.design.expr_text import split_linear, to_text

    ex = model.exprs
    if "dynamics" in ex:
        try:
            f0, coeffs = split_linear(ex["dynamics"].tree, model.param_names)
            return ({q: to_text(coeffs.get(q, ("num", 0.0))) for q in model.param_names},
                    to_text(f0))
        except ValueError:
            return ({q: str(model.phi[j]) for j, q in enumerate(model.param_names)},
                    str(model.f0))
    return ({q: ex[f"regressor.{q}"].text for q in model.param_names}, ex["known"].text)


def _rng(r: tuple[float, float]) -> str:
    lo, hi = r
    return f"{lo:.6g}" if abs(hi - lo) <= 1e-12 * max(1.0, abs(hi)) else f"{lo:.6g} .. {hi:.6g}"


def design_text(d: Design) -> str:
    """A readable report of the design (what ``dcarc-gen check`` prints)."""
    lin, g, spec = d.lin, d.gains, d.spec
    c = spec.controller
    out: list[str] = []
    w = out.append
    w(f"dcarc-gen {__version__} design report: {d.name}")
    w("=" * len(out[0]))
    law = {"dcarc": "DCARC, desired compensation [33]",
           "arc": "ARC, regressor of the measured state (theory §1)",
           "drc": "DRC, no adaptation (Γ = 0)"}[d.law]
    w(f"law: {law}; n = {d.n}, n_c = {d.n_c}, {d.n_p} parameter(s); T = {d.sample_time:g} s")
    w("")
    inertia = d.inertia
    if inertia is None:
        w("Plant  ẋ_n = f_0(x,t) + φ(x,t)ᵀθ + Δ + u,  |Δ| ≤ δ")
    else:
        q = inertia.name
        w(f"Plant  {q}·ẋ_n = u + f_0(x,t) + φ(x,t)ᵀθ + Δ,  |Δ| ≤ δ  (unknown inertia, theory §10)")
        w(f"  {q} (theta_hat[0], regressor −y_d^(n){' and −m for ARC' if d.law == 'arc' else ''})"
          f"    {q} ∈ [{inertia.minimum:g}, {inertia.maximum:g}], {q}̂(0) = {d.theta0[0]:g}, "
          f"Γ = {d.adaptation.gamma[0]:g}, nominal {q}_n = {inertia.nominal:g} "
          f"(Δ{q} = {inertia.mismatch:g})")
    phis, f0_text = plant_texts(d.model)
    for name, phi in phis.items():
        p = spec.plant.parameters[name]
        w(f"  φ_{name} = {phi}    θ ∈ [{p.min:g}, {p.max:g}], θ̂(0) = {p.theta0:g}, "
          f"Γ = {d.adaptation.gamma[d.param_names.index(name)]:g}")
    w(f"  f_0 = {f0_text}  ({c.known_term} compensation)")
    w(f"  δ = {d.model.exprs['delta'].text}")
    if d.model.envelope is None:
        w(f"  y_d(t) = {d.model.exprs['reference'].text}")
    else:
        w("  y_d: any trajectory inside the envelope " + ", ".join(
            f"[{lo:g}, {hi:g}]" for lo, hi in d.model.envelope) + " (y_d .. y_d^(n))")
    w("")
    w("Sliding dynamics G_ξ [26] and compensator [24]")
    w(f"  L_ξ = {np.array2string(lin.L_xi, precision=6)}")
    if d.n_c:
        scaling = np.array2string(lin.scaling, precision=4)
        w(f"  realisation: {d.realisation} (state scaling {scaling})")
        w("  A_c =\n" + _fmt_mat(lin.A_c))
        w("  B_c =\n" + _fmt_mat(lin.B_c))
        w("  C_c =\n" + _fmt_mat(lin.C_c))
    if d.anti_windup is not None:
        aw = d.anti_windup
        w(f"  anti-wind-up: |x_c| ≤ {np.array2string(aw.box, precision=6)} (clamp); in the "
          f"domain |ξ| ≤ {aw.xi_bound:.6g}, |u| ≤ {aw.u_bound:.6g} even after a jam")
    if lin.m:
        w("  A_ξ [29] =\n" + _fmt_mat(lin.A_xi))
        w("  achieved poles: " + ", ".join(_pole(z) for z in
                                           sorted(lin.poles, key=lambda z: (z.real, z.imag))))
        if d.requested_poles.size:
            w("  requested:      " + ", ".join(_pole(z) for z in sorted(
                d.requested_poles, key=lambda z: (z.real, z.imag))))
        w("  Q_ξ =\n" + _fmt_mat(lin.Q_xi))
        w("  P_ξ [30] =\n" + _fmt_mat(lin.P_xi))
        w(f"  eig P_ξ: {np.array2string(np.linalg.eigvalsh(lin.P_xi), precision=6)}; "
          f"λ_min(Q_ξ) = {lin.lambda_min_Q:.6g}, λ_max(P_ξ) = {lin.lambda_max_P:.6g}, "
          f"k_0 = {lin.k0:.6g}")
    else:
        w("  n = 1 without compensator: ξ = e_1, no x_ξ (Theorem 2)")
    w("")
    w("Bounds and gains")
    if d.bounds.auto is not None:
        for bound in d.bounds.auto:
            w(f"  δ_φ,{bound.state} = {bound.upper:.6g}  (interval bound; sampled sup "
              f"{bound.sampled:.6g})")
    elif d.law == "arc":
        w("  δ_φ: not used by ARC")
    else:
        w("  δ_φ = " + ", ".join(map(str, c.delta_phi)) + "  (explicit)")
    w(f"  k_ξ = {c.k_xi:g}, ε = {c.epsilon:g}, robust term: {c.robust_term}" +
      (f", output limited to ±{c.u_limit:g}" if c.u_limit is not None else ""))
    w(f"  sampled on a grid of {g.grid}; 'proved ≤' bounds hold over the whole domain "
      "(interval branch and bound)")
    w(f"  k_s1 over the domain: {_rng(g.gain)}   (required by [34]: {_rng(g.required)}, "
      f"proved ≤ {g.required_upper:.6g}; {g.condition})")
    w(f"  h [14] over the domain: {_rng(g.h)}   (proved ≤ {g.h_upper:.6g})")
    w(f"  total gain on ξ: {_rng(g.gain_total)} (proved ≤ {g.gain_total_upper:.6g});  cross "
      f"gain ‖B_ξᵀP_ξ‖ = {cross_gain(d):.6g}")
    w(f"  total gain by term where largest: {g.breakdown_text()}; knob: {g.dominant[1]}")
    b = d.backstepping
    if b is not None:
        r, i = b.gains, b.info
        assert r is not None
        w("")
        w("Backstepping with input dynamics (paper §5, theory §4)")
        if i["delta_phi_u_auto"] is not None:
            a1, a2 = i["delta_phi_u_auto"]
            w(f"  δ_φu1 = {a1.upper:.6g} (‖∂(φ_uᵀθ)/∂x‖), δ_φu2 = {a2.upper:.6g} "
              f"(|∂(φ_uᵀθ)/∂u|)  [44], interval bounds")
        w(f"  ε_u = {i['epsilon_u']:g}, g_u = {i['g_u']:g}, d_2 = {i['d2']:.6g}, "
          f"d_ξ = {i['d_xi']:g}")
        w(f"  sampled on a grid of {r.grid}")
        w(f"  k_su used: {_rng(r.gain)};  required by [55]: {_rng(r.required)} (proved ≤ "
          f"{r.required_upper:.6g}; {r.condition})")
        w(f"  h_u [52]: {_rng(r.h)} (proved ≤ {r.h_upper:.6g});  total gain on z_u: "
          f"{_rng(r.gain_total)} (proved ≤ {r.gain_total_upper:.6g})")
        w(f"  total gain on z_u by term where largest: {r.breakdown_text()}; knob: "
          f"{r.dominant[1]}")
        w(f"  (total gain on z_u)·T = {r.gain_T:.4g} (proved ≤ {r.gain_T_upper:.4g});  "
          "spectral radius of the "
          f"linearised sampled loop: {r.rho_at_max:.6f}")
        w("  expression size (CasADi instructions): " +
          ", ".join(f"{k} {v}" for k, v in i["nodes"].items()))
    w("")
    if b is not None:
        w("Theorem 4 [56]")
        w(f"  λ_V = {d.lambda_V:.6g}   ε_V = ε + ε_u = {d.epsilon_V:.6g}   final bound on "
          f"V_su: ε_V/λ_V = {d.final_bound:.6g}")
    else:
        w("Theorem 3 [38]" if d.n > 1 or d.n_c else "Theorem 2 [9]")
        w(f"  λ_V = {d.lambda_V:.6g}   final bound on V: ε/λ_V = {d.final_bound:.6g}")
        if inertia is not None:
            q = inertia.name
            if np.isfinite(lin.lambda_V_x):
                w(f"  with V = ½x_ξᵀP_ξx_ξ + ½{q}ξ²: λ_V = min{{(λ_min(Q_ξ) − k_0)/"
                  f"λ_max(P_ξ) = {lin.lambda_V_x:.6g}, 2k_ξ/{q}_max = "
                  f"{2 * c.k_xi / inertia.maximum:.6g}}}; |e_1| from V with ½{q}ξ² ≥ "
                  f"½{q}_min ξ²")
            else:  # n = 1 without compensator: no x_ξ
                w(f"  with V = ½{q}ξ² (no x_ξ): λ_V = 2k_ξ/{q}_max = "
                  f"{2 * c.k_xi / inertia.maximum:.6g}; |e_1| from V with ½{q}ξ² ≥ "
                  f"½{q}_min ξ²")
            if d.law != "arc" and lin.m:
                w(f"  mismatch ({q} − {q}_n)·m, m = K_x x_ξ + K_ξ ξ: ‖K_x‖ = "
                  f"{np.linalg.norm(inertia.K_x):.6g}, |K_ξ| = {abs(inertia.K_xi):.6g}; "
                  f"δ_x += {inertia.extra_delta_x:.6g}, δ_ξ += {inertia.extra_delta_xi:.6g}")
    w(f"  guaranteed final accuracy |e_1(∞)| ≤ {d.e1_final_bound:.6g}")
    w("")
    w("Sampled loop")
    bear = g.gain_bearable
    w(f"  theory asks for a total gain up to {g.gain_total[1]:.6g}; the sampled linear loop "
      f"bears up to {bear:.6g}" if math.isfinite(bear) else
      f"  theory asks for a total gain up to {g.gain_total[1]:.6g}; sampled loop bound: n/a")
    per = "" if inertia is None else f" / {inertia.name}_min"
    w(f"  (total gain)·T{per} = {g.gain_T:.4g} sampled, proved ≤ {g.gain_T_upper:.4g}  "
      f"(warn > {c.limits.warn_gain_T:g}, refuse > "
      f"{c.limits.max_gain_T:g});  fastest |pole|·T = {fastest_pole_T(d):.4g}")
    w(f"  spectral radius of the sampled error loop: {g.rho_at_min:.6f} (min gain) .. "
      f"{g.rho_at_max:.6f} (max gain)")
    ra = d.adaptation_rate
    w(f"  adaptation as a gain: ω_a = √(φ_dᵀΓφ_d) ≤ {ra.omega:.4g} 1/s, ω_a·T = {ra.omega_T:.3g}"
      f"  (same limits as (total gain)·T)" + (f"; mostly {ra.dominant}" if ra.dominant else ""))
    w("")
    w("Guarantee: " + ("CERTIFIED" if d.certified else "NOT CERTIFIED"))
    for line in d.certificate:
        w("  - " + line)
    if d.warnings:
        w("")
        w("Warnings")
        for line in d.warnings:
            w("  ! " + line)
    return "\n".join(out) + "\n"
