"""What ``tune`` prints and writes: the report, the tuned YAML and the trade-off plot."""

from __future__ import annotations

import io
import math
from typing import cast

from dcarc_gen.spec.schema import Spec
from dcarc_gen.tune.search import TuneResult


def tuned_yaml(original_text: str, result: TuneResult) -> str:
    """The input spec with the tuned values filled in (comments kept by ruamel)."""
    from ruamel.yaml import YAML

    y = YAML(typ="rt")
    y.preserve_quotes = True
    doc = y.load(original_text)
    c = result.spec.controller
    ctrl = doc["controller"]
    searched = set(result.searched)
    if c.poles is not None and "omega" in searched:
        ctrl["poles"] = [round(float(cast(float, p)), 6) for p in c.poles]  # tuned: numbers
        if "l" in ctrl:
            del ctrl["l"]
        comp = ctrl.get("compensator")
        if isinstance(comp, dict) and "k_I" in comp:
            del comp["k_I"]
    if "k_xi" in searched:
        ctrl["k_xi"] = round(float(c.k_xi), 6)
    if "epsilon" in searched:
        ctrl["epsilon"] = float(f"{c.epsilon:.6g}")
    if "q_scale" in searched:
        q = c.Q_xi
        ctrl["Q_xi"] = float(f"{q:.6g}") if isinstance(q, float) else q
    if "gamma" in searched and isinstance(c.gamma, dict):
        ctrl["gamma"] = {k: float(f"{v:.6g}") for k, v in c.gamma.items()}
    for k in ("epsilon_u", "g_u"):
        if k in searched:
            bs = ctrl.setdefault("backstepping", {})
            bs[k] = float(f"{getattr(c.backstepping, k):.6g}")
    if "k_su" not in result.kept and c.backstepping.k_su == "auto" and \
            isinstance(ctrl.get("backstepping"), dict) and "k_su" in ctrl["backstepping"]:
        ctrl["backstepping"]["k_su"] = "auto"
    buf = io.StringIO()
    y.dump(doc, buf)
    return buf.getvalue()


def _knobs_line(spec: Spec) -> str:
    c = spec.controller
    parts = [f"poles {', '.join(f'{p:.4g}' for p in (c.poles or []))}" if c.poles else
             f"l {c.l}" if c.l else "", f"k_ξ = {c.k_xi:.4g}", f"ε = {c.epsilon:.4g}"]
    if not isinstance(c.Q_xi, str):
        parts.append(f"Q_ξ = {c.Q_xi}")
    g = spec.gamma_vector()
    parts.append("Γ = " + ", ".join(f"{q} {v:.4g}" for q, v in zip(spec.adapted_names(), g)))
    if spec.has_input_dynamics:
        b = c.backstepping
        parts.append(f"ε_u = {b.epsilon_u if b.epsilon_u is not None else c.epsilon:.4g}")
        parts.append(f"g_u = {b.g_u if b.g_u is not None else c.k_xi:.4g}")
        parts.append(f"k_su = {c.backstepping.k_su}")
    return "; ".join(p for p in parts if p)


def _sim_lines(label: str, sim, bound: float, u_max) -> list[str]:
    if sim is None:
        return []
    lines = [f"  closed loop ({label}, generated C, {sim.runs} runs incl. θ-box corners with "
             f"|e_1(0)| = {sim.initial_error:.3g}): {'PASS' if sim.passed else 'FAIL'}",
             f"    {'':22s}{'simulated':>12s}  {'limit / guarantee':>18s}",
             f"    {'peak |u|':22s}{sim.peak_u:12.4g}  " +
             (f"{u_max:18.4g}" if u_max else f"{'(no --u-max)':>18s}"),
             f"    {'max |e_1|':22s}{sim.max_e1:12.4g}  {'(transient)':>18s}",
             f"    {'max |e_1| after trans.':22s}{sim.max_e1_after:12.4g}  {bound:18.4g}"]
    if sim.theta_motion:
        lines.append("    θ̂ moved (fraction of its box): " + ", ".join(
            f"{q} {v:.2f}" for q, v in sim.theta_motion.items()))
    if not sim.passed:
        lines.append(f"    rejected: {sim.reason}")
    return lines


def report_text(result: TuneResult, accuracy, rate, u_max) -> str:
    b = result.best
    lines = [f"tune: target guaranteed |e_1| ≤ {accuracy:g}" +
             (f", λ_V ≥ {rate:g}" if rate else "") + (f", |u| ≤ {u_max:g}" if u_max else ""),
             f"  {result.evaluations} designs evaluated in {result.generations} generations"
             f" ({result.seconds:.1f} s); searched: {', '.join(result.searched) or '-'}; "
             f"kept as given: {', '.join(result.kept) or '-'}",
             "  constraints (margin = log ratio, ≥ 0 when met):"]
    for k, v in sorted(b.margins.items(), key=lambda kv: kv[1]):
        lines.append(f"    {k:10s} {v:+.3f}{'   <- binding' if k == b.binding else ''}")
    lines.append(f"  {_knobs_line(result.spec)}")
    lines.append(f"  guaranteed |e_1| ≤ {b.e1:.4g}; λ_V = {b.lambda_V:.4g}; total gain"
                 f"{_per_min(result.spec)} {b.gain:.4g}")
    lines += _sim_lines("winner" if result.feasible else "best", result.sim, b.e1, u_max)
    if result.runner_up is not None:
        lines.append(f"  runner-up: {_knobs_line(cast(Spec, result.runner_up_spec))}; guaranteed "
                     f"|e_1| ≤ {result.runner_up.e1:.4g}")
        lines += _sim_lines("runner-up", result.runner_up_sim, result.runner_up.e1, u_max)
    for values, why in result.rejected:
        lines.append("  rejected finalist (" + ", ".join(f"{k} {v:.4g}" for k, v in
                                                      values.items()) + f"): {why}")
    if result.cpu is not None:
        lines.append("  " + result.cpu.text(result.spec.controller.sample_time))
    for note in result.notes:
        lines.append(f"  note: {note}")
    slow = [q for q, v in (result.sim.theta_motion.items() if result.sim else ()) if v < 0.1]
    if "gamma" in result.kept and slow:
        lines.append(f"  note: θ̂ of {', '.join(slow)} moved less than a tenth of its box: Γ "
                     "is kept as given; `tune: {free: [gamma]}` in the spec lets tune scale "
                     "it by the regressors")
    elif "gamma" in result.searched and slow:
        lines.append(f"  note: adaptation too slow to matter for {', '.join(slow)}: θ̂ moved "
                     "less than a tenth of its box in the runs (the robust term does the work)")
    if not result.feasible:
        lines.append(f"  NO DESIGN: the binding constraint is '{result.binding}'")
        T = result.spec.controller.sample_time
        lines.append(f"  best guaranteed accuracy at T = {T:g} s: " + (
            f"{result.best_accuracy:.4g}" if math.isfinite(result.best_accuracy)
            else result.best_accuracy_reason or "none found"))
        lines.append(f"  E = {accuracy:g} " + (
            f"becomes reachable at sample times up to {result.longest_sample_time:.4g} s"
            if math.isfinite(result.longest_sample_time) else
            f"is not reachable by a shorter sample time: "
            f"{result.sample_time_reason or 'none found'}"))
    lines.append("  trade-off (sample time → best certified accuracy found): " + ", ".join(
        f"{T:.3g} s → " + (f"{e:.3g}" if math.isfinite(e) else "none")
        for T, e in result.tradeoff))
    return "\n".join(lines) + "\n"


def _per_min(spec: Spec) -> str:
    """`` / M_min`` when the gains are divided by the smallest inertia (theory §10)."""
    inertia = spec.plant.inertia
    return "" if inertia is None else f" / {inertia.name}_min"


def tradeoff_plot(result: TuneResult, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    T = [t for t, e in result.tradeoff if math.isfinite(e)]
    E = [e for t, e in result.tradeoff if math.isfinite(e)]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(T, E, "o-")
    ax.set_xlabel("sample time T [s]")
    ax.set_ylabel("best certified |e₁| found")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title("accuracy vs sample time")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
