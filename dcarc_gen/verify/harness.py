"""Verification harness: runs, Monte Carlo, controller comparison, report files.

What a user shows a reviewer: the generated C in closed loop against the true
plant, the bound of the theorem that applies (Theorem 2 [9], 3 [38] or 4 [56])
checked along every run, DCARC against ARC and DRC with identical gains over
several paired runs (theory §5, claims 3–4), and a Monte Carlo over random plants
in the spec's uncertainty set.
"""

from __future__ import annotations

import csv
import json
import math
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import cast

import casadi as ca
import numpy as np

from dcarc_gen.design.pipeline import Design
from dcarc_gen.design.pipeline import design as make_design
from dcarc_gen.errors import SpecError
from dcarc_gen.spec.names import scenario_name_problem
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.spec.schema import Spec, source_map
from dcarc_gen.verify import plots, simulate, trajectory
from dcarc_gen.verify.metrics import V_TOLERANCE, RunResult, evaluate, theorem_of
from dcarc_gen.verify.scenarios import resolve

SUMMARY_KEYS = ["max_abs_e1", "max_abs_e1_after_transient", "max_abs_e1_first_second",
                "iae_e1_first_second",
                "rms_e1_after_transient", "final_abs_e1", "max_abs_u", "rms_du",
                "theta_error_final", "theta_error_rms", "V_0", "V_over_bound_max"]


def default_scenarios(d: Design) -> list[Scenario]:
    """A nominal run (random θ and Δ) and a Δ ≡ 0 run, when the spec names none."""
    no_trajectory(d, "simulate")
    width = np.diff(d.spec.domain[d.model.state_names[0]])[0]
    e0 = 0.02 * float(width)
    # ignore[call-arg]: Scenario's defaults are Field(default, ..) positionally, which
    # mypy does not read as defaults without the pydantic plugin
    return [Scenario(  # type: ignore[call-arg]
                name="nominal", theta="random", delta="random", duration=2.0,
                initial_error=e0, seed=1),
            Scenario(  # type: ignore[call-arg]
                name="no-delta", theta="random", delta=0.0, duration=10.0,
                initial_error=e0, seed=2)]


def no_trajectory(d: Design, what: str) -> None:
    """Refuse ``what`` on an envelope design when it would need a trajectory of its own."""
    if d.model.envelope is not None:
        raise source_map(d.spec).error(("reference", "envelope"), f"the spec's reference is "
                                       f"an envelope: {what} needs scenarios that bring "
                                       "their own trajectories (scenarios: - reference: "
                                       "<expression of t>, inside the envelope), and none is "
                                       "given")


@dataclass
class Outcome:
    """Results of a command, with the files written."""

    results: list
    files: list = field(default_factory=list)
    text: str = ""
    rows: list = field(default_factory=list)
    designs: dict = field(default_factory=dict)  # compare: (law, Γ scale) -> Design
    logs: list = field(default_factory=list)  # scenario runs: the RunLog of each result

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.results)


def run_one(d: Design, sc: Scenario, index: int = 0, backend: str = "c", lib=None):
    d = trajectory.for_scenario(d, sc)  # an envelope design runs the scenario's trajectory
    rs = resolve(sc, d, index)
    log = simulate.run(d, rs, backend, lib)
    return rs, log, evaluate(d, rs, log)


def _fmt(v) -> str:
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def _checks_text(r: RunResult) -> list[str]:
    out = []
    for name, (ok, detail) in r.checks.items():
        mark = "n/a" if ok is None else ("PASS" if ok else "FAIL")
        out.append(f"- {mark} {name}: {detail}")
    for v in r.violations:
        out.append(f"- INVALID SCENARIO: {v}")
    return out


def _file_stems(scenarios: list[Scenario]) -> list[str]:
    """The scenario names as parts of file names, refused when unsafe or repeated.

    The schema refuses such names in specs and scenario files; this guards scenarios
    built in code (``model_copy`` skips validation) before anything is run.
    """
    seen: dict[str, int] = {}
    for i, sc in enumerate(scenarios):
        problem = scenario_name_problem(sc.name)
        if problem is None and sc.name.lower() in seen:
            problem = (f"scenario name '{sc.name}' is used twice (also "
                       f"scenarios[{seen[sc.name.lower()]}]): its files would overwrite "
                       "the other's")
        if problem is not None:
            raise SpecError(("scenarios", i, "name"), problem)
        seen[sc.name.lower()] = i
    return [sc.name for sc in scenarios]


def save_signals(path: Path, log, r: RunResult) -> Path:
    np.savez_compressed(path, t=log.t, x=log.x, u=log.u, theta_hat=log.theta_hat, xc=log.xc,
                        Delta=log.Delta, delta=log.delta, codes=log.codes, noise=log.noise,
                        e=r.signals["e"], xi=r.signals["xi"], V=r.signals["V"],
                        V_bound=r.signals["bound"], e1_bound=r.signals["e1_bound"])
    return path


def _delta_text(rs) -> str:
    """What Δ (and Δ_u) of a resolved scenario is, for the report."""
    parts = rs.delta_expr if isinstance(rs.delta_expr, tuple) else (rs.delta_expr,)
    names = ("Δ", "Δ_u")
    return ", ".join(f"{n} = {'random family' if p is None else p}"
                     for n, p in zip(names, parts))


def _json_value(v):
    """A metric as JSON: non-finite numbers as null."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    return v


def result_json(r: RunResult) -> dict:
    """One run's verdicts and metrics as JSON-ready data (``results.json``)."""
    return {"name": r.name, "law": r.law, "theorem": r.theorem, "passed": r.passed,
            "valid_scenario": r.valid_scenario,
            "checks": {k: {"passed": ok, "detail": detail}
                       for k, (ok, detail) in r.checks.items()},
            "violations": list(r.violations),
            "metrics": {k: _json_value(v) for k, v in r.metrics.items()}}


def simulate_scenarios(d: Design, scenarios: list[Scenario], backend: str = "c",
                       out_dir: Path | None = None, plot: bool = True) -> Outcome:
    """Run each scenario once; write signals, plots, results.json and report.md.

    Parameters
    ----------
    d : Design
    scenarios : list of Scenario
    backend : {"c", "python"}
    out_dir : Path, optional
        Where the files go (nothing is written without it).
    plot : bool
        Write the PNG plots.

    Returns
    -------
    Outcome
    """
    stems = _file_stems(scenarios)  # before any run: a bad name must not cost a simulation
    thm = theorem_of(d)
    results, logs, files, lines = [], [], [], [f"# dcarc-gen verification: {d.name}", "",
                                     f"law {d.law}, T = {d.sample_time:g} s, backend {backend}, "
                                     f"checked against {thm.label}: λ_V = {d.lambda_V:.4g}, "
                                     f"guaranteed final |e₁| ≤ {d.e1_final_bound:.4g}", "",
                                     f"max {thm.V}/bound is taken over t > 0 (at t = 0 the "
                                     f"bound equals {thm.V}(0)); θ̂ errors are in units of "
                                     "the box width θ_max − θ_min (RMS over the parameters).",
                                     ""]
    for sc, stem in zip(scenarios, stems):
        rs, log, r = run_one(d, sc, 0, backend)  # the simulator is built and cached per Δ
        results.append(r)
        logs.append(log)
        lines += [f"## {rs.name}: {'PASS' if r.passed else 'FAIL'}", "",
                  f"true θ = {np.array2string(rs.theta, precision=4)}, {_delta_text(rs)}, "
                  f"noise σ = {np.array2string(rs.noise_sigma, precision=3)}, "
                  f"{rs.duration:g} s", ""]
        lines += _checks_text(r) + ["", "| metric | value |", "|---|---|"]
        lines += [f"| {k} | {_fmt(v)} |" for k, v in r.metrics.items()] + [""]
        if out_dir is not None:
            out_dir.mkdir(parents=True, exist_ok=True)
            files.append(save_signals(out_dir / f"signals_{stem}.npz", log, r))
            if plot:
                for f in plots.run_plots(d, rs, log, r, out_dir, stem):
                    files.append(f)
                    lines.append(f"![{f.stem}]({f.name})")
                lines.append("")
    if out_dir is not None and plot:
        out_dir.mkdir(parents=True, exist_ok=True)
        files.append(plots.sliding_bode(d, out_dir / "sliding_bode.png"))
        lines += ["## Sliding dynamics", "", "G_ξ(s) [26], e₁ = G_ξ ξ: the poles the design "
                  "placed.", "", "![G_ξ Bode plot](sliding_bode.png)", ""]
    text = "\n".join(lines) + "\n"
    if out_dir is not None:
        data = {"name": d.name, "law": d.law, "theorem": thm.label, "backend": backend,
                "V_over_bound": "maximum over t > 0; V_0 is V at t = 0",
                "theta_error": "RMS over the parameters of (θ̂ − θ)/(θ_max − θ_min)",
                "guaranteed_final_abs_e1": _json_value(d.e1_final_bound),
                "runs": [result_json(r) for r in results]}
        (out_dir / "results.json").write_text(json.dumps(data, indent=2, allow_nan=False,
                                                         ensure_ascii=False) + "\n")
        files.append(out_dir / "results.json")
        (out_dir / "report.md").write_text(text)
        files.append(out_dir / "report.md")
    return Outcome(results, files, text, logs=logs)


# ----------------------------------------------------------- Monte Carlo

_WORKER: dict = {}


def _worker_init(spec_json: str, lib: str):
    spec = Spec.model_validate_json(spec_json)
    _WORKER["design"] = make_design(spec)
    _WORKER["lib"] = lib


def _worker_run(args):
    sc_json, index = args
    d = _WORKER["design"]
    sc = Scenario.model_validate_json(sc_json)
    _, _, r = run_one(d, sc, index, "c", _WORKER["lib"])
    r.signals = {}
    return index, r


def monte_carlo(d: Design, runs: int, duration: float = 2.0, jobs: int | None = None,
                seed: int = 0, progress: bool = True, out_dir: Path | None = None,
                scheduler: str | None = None) -> Outcome:
    """``runs`` random scenarios (θ uniform in Ω_θ, Δ from the δ-bounded family).

    The runs go to a local process pool of ``jobs`` processes, or with ``scheduler``
    (a Dask scheduler address) to that cluster (:mod:`dcarc_gen.verify.cluster`); the
    results are the same, run for run, bit for bit.
    """
    no_trajectory(d, "monte carlo (--runs)")
    if scheduler is not None:
        from dcarc_gen.verify import cluster

        cluster.require()  # before the simulator's build
    lib = simulate.build_simulator(d, (None, None) if d.backstepping is not None else None)
    width = float(np.diff(d.spec.domain[d.model.state_names[0]])[0])
    rng = np.random.default_rng([seed, 104729])
    # ignore[call-arg]: Scenario's defaults are Field(default, ..) positionally, which
    # mypy does not read as defaults without the pydantic plugin
    tasks = [(Scenario(  # type: ignore[call-arg]
                  name="mc", theta="random", delta="random", duration=duration,
                  initial_error=float(rng.uniform(0.0, 0.02 * width)),
                  seed=seed).model_dump_json(), i) for i in range(runs)]
    jobs = jobs or os.cpu_count() or 1
    results: list = [None] * runs
    bar = _progress(runs, progress)
    if scheduler is not None:
        results = cluster.map_runs(scheduler, tasks, d.spec.model_dump_json(), str(lib),
                                   bar.update)
    elif jobs > 1 and runs > 1:
        with ProcessPoolExecutor(max_workers=jobs, initializer=_worker_init,
                                 initargs=(d.spec.model_dump_json(), str(lib))) as ex:
            for index, r in ex.map(_worker_run, tasks):
                results[index] = r
                bar.update(1)
    else:
        for sc_json, i in tasks:
            _, _, r = run_one(d, Scenario.model_validate_json(sc_json), i, "c", lib)
            r.signals = {}
            results[i] = r
            bar.update(1)
    bar.close()
    text = monte_carlo_summary(d, results)
    files = []
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        with open(out_dir / "monte_carlo.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["run", "passed", "valid"] + SUMMARY_KEYS)
            for i, r in enumerate(results):
                w.writerow([i, r.passed, r.valid_scenario] + [r.metrics[k] for k in SUMMARY_KEYS])
        files.append(out_dir / "monte_carlo.csv")
        files.append(plots.monte_carlo_plot(results, out_dir / "monte_carlo.png",
                                            theorem_of(d)))
        (out_dir / "report.md").write_text(text + "\n![histograms](monte_carlo.png)\n")
        files.append(out_dir / "report.md")
    return Outcome(results, files, text)


def monte_carlo_summary(d: Design, results: list) -> str:
    """The Monte Carlo report: violations, failures, percentiles and the worst case."""
    n = len(results)
    thm = theorem_of(d)
    viol = sum(1 for r in results if r.checks["V_bound"][0] is False)
    invalid = sum(1 for r in results if not r.valid_scenario)
    failed = sum(1 for r in results if not r.passed)
    lines = [f"# Monte Carlo: {d.name}, {n} runs", "",
             f"- bound violations (V > {V_TOLERANCE} × {thm.tag}): {viol} ({thm.label}; "
             f"{thm.V}/bound over t > 0)",
             f"- runs failing any check: {failed}", f"- invalid scenarios: {invalid}",
             "- θ̂ errors in units of the box width (RMS over the parameters)", "",
             "| metric | median | 90 % | 99 % | worst |", "|---|---|---|---|---|"]
    for k in ("max_abs_e1_after_transient", "rms_e1_after_transient", "max_abs_u",
              "theta_error_final", "V_0", "V_over_bound_max"):
        vals = np.array([r.metrics[k] for r in results], dtype=float)
        q = np.nanpercentile(vals, [50, 90, 99])
        lines.append(f"| {k} | {q[0]:.4g} | {q[1]:.4g} | {q[2]:.4g} | {np.nanmax(vals):.4g} |")
    return "\n".join(lines) + "\n"


def _progress(total: int, enabled: bool):
    try:
        from tqdm import tqdm

        return tqdm(total=total, disable=not enabled, desc="runs", unit="run")
    except ImportError:  # pragma: no cover - tqdm is a dependency
        class _Null:
            def update(self, k):
                pass

            def close(self):
                pass

        return _Null()


# ------------------------------------------------------------ comparison
#
# Every law runs with the gains of the DCARC design of the spec (k_s1, k_ξ, ε, the
# poles, Q_ξ, k_0 and, with input dynamics, the z_u stage): only the law and Γ differ.
# Each variant runs on the same R scenarios (seeds base.seed … base.seed + R − 1: the
# true θ, the Δ of the family and the noise differ from run to run and are the same
# for every law), so the runs are paired. For a metric M and two variants A and B,
# r_i = ln(M_A,i / M_B,i) over the R runs; A did better when mean(r) < 0,
# |mean(r)| > SPREAD_FACTOR × sd(r) (the run-to-run spread), every r_i has the sign of
# the mean, and the difference exceeds MIN_RELATIVE_DIFFERENCE; otherwise there is
# no clear winner (always with R = 1: one run shows no spread).

SPREAD_FACTOR = 2.0
MIN_RELATIVE_DIFFERENCE = 0.01
DEFAULT_COMPARE_RUNS = 3
VERDICT_METRICS = (("rms_e1_after_transient", "RMS tracking error after the transient"),
                   ("iae_e1_first_second", "transient (∫|e₁| over the first second)"),
                   ("theta_error_rms", "RMS parameter-estimate error (box-normalised)"),
                   ("rms_du", "control chatter (RMS Δu)"))
NO_ARC_BACKSTEPPING = ("ARC has no backstepping form here: with input dynamics the "
                       "backstepping of paper §5 differentiates α_a, which for ARC depends on "
                       "the measured state (theory §4); DCARC is compared with DRC only")


def _scaled_gamma(g, scale: float):
    if isinstance(g, dict):
        return {k: v * scale for k, v in g.items()}
    if isinstance(g, list):
        return [v * scale for v in g]
    return g * scale


def _constant_k_s1(ref: Design) -> float | None:
    """The DCARC k_s1 when it is one number over the domain (δ_φ auto or constant), else
    None (an explicit δ_φ that depends on x or t makes k_s1 of [34] vary)."""
    f = ref.stages[0].functions["control"]
    args = {f.name_in(i): ca.SX.sym(f.name_in(i), f.size1_in(i)) for i in range(f.n_in())}
    k = f.call(args)["k_s1"]
    if ca.depends_on(k, ca.vertcat(*args.values())):
        return None
    return float(ca.evalf(k))


def law_design(spec: Spec, law: str, gamma_scale: float,
               reference: Design | None = None) -> tuple[Design, list[str]]:
    """The same spec with another law and Γ scaled (DRC: Γ = 0), with the gains of
    ``reference``.

    Parameters
    ----------
    spec : Spec
    law : {"dcarc", "arc", "drc"}
    gamma_scale : float
        Factor on the spec's Γ.
    reference : Design, optional
        The DCARC design whose gains every law keeps. ARC's automatic Q_ξ, k_0 and
        k_s1 of [34] would differ (ARC needs no δ_φ), so they are set to the
        reference's: ARC then differs from DCARC in its regressor (the measured
        state) and Γ only.

    Returns
    -------
    (Design, list of str)
        The design, and notes on gains that could not be made identical.
    """
    ctrl = spec.controller
    update: dict = {"law": law, "gamma": _scaled_gamma(ctrl.gamma, gamma_scale)}
    notes: list[str] = []
    if law == "arc" and reference is not None:
        if reference.lin.m:
            update["Q_xi"] = reference.lin.Q_xi.tolist()
            update["k0"] = float(reference.lin.k0)
        k = _constant_k_s1(reference)
        if k is None:
            k = float(reference.gains.gain[1])
            notes.append(f"DCARC's k_s1 varies over the domain (δ_φ depends on the state); "
                         f"a spec's k_s1 is one number, so ARC uses DCARC's largest, "
                         f"k_s1 = {k:.6g}")
        update["k_s1"] = k
    new = spec.model_copy(update={"controller": ctrl.model_copy(update=update)})
    new._source_map = spec._source_map
    return make_design(new), notes


def shared_gains(d: Design) -> dict:
    """The gains a comparison keeps identical across laws (everything but the law and Γ).

    Parameters
    ----------
    d : Design

    Returns
    -------
    dict
        k_s1 (range over the domain), k_ξ, ε, the poles of A_ξ, L_ξ, C_c, Q_ξ, k_0
        and, with input dynamics, k_su (range), ε_u, g_u, d_2 and d_ξ.
    """
    c = d.spec.controller
    out = {"k_s1": tuple(float(v) for v in d.gains.gain), "k_xi": float(c.k_xi),
           "epsilon": float(c.epsilon),
           "poles": tuple(sorted((complex(z) for z in d.lin.poles),
                                 key=lambda z: (z.real, z.imag))),
           "L_xi": tuple(np.asarray(d.lin.L_xi, float).ravel()),
           "C_c": tuple(np.asarray(d.lin.C_c, float).ravel()),
           "Q_xi": tuple(np.asarray(d.lin.Q_xi, float).ravel()), "k0": float(d.lin.k0),
           "robust_term": c.robust_term}
    b = d.backstepping
    if b is not None:
        assert b.gains is not None
        out["k_su"] = tuple(float(v) for v in b.gains.gain)
        out.update({k: float(b.info[k]) for k in ("epsilon_u", "g_u", "d2", "d_xi")})
    return out


def gain_differences(a: Design, b: Design, rtol: float = 1e-9) -> list[str]:
    """The names of the :func:`shared_gains` in which two designs differ."""
    ga, gb = shared_gains(a), shared_gains(b)
    diff = []
    for k in ga:
        x, y = ga[k], gb.get(k)
        if isinstance(x, str) or y is None or isinstance(y, str):
            same = x == y
        else:
            xa, ya = np.atleast_1d(np.asarray(x)), np.atleast_1d(np.asarray(y))
            same = xa.shape == ya.shape and bool(np.allclose(xa, ya, rtol=rtol, atol=0))
        if not same:
            diff.append(k)
    return diff


def paired_verdict(a, b) -> tuple[int, str]:
    """Whether A or B has the clearly lower metric over paired runs.

    Parameters
    ----------
    a, b : sequence of float
        The metric of A and of B in the same R runs (same plant, Δ and noise).

    Returns
    -------
    (int, str)
        −1 when A is clearly lower, +1 when B is, 0 for no clear winner; and the
        difference as "−23 % ± 4 %" (geometric mean of A/B − 1 and the run-to-run
        spread of ln(A/B) as a percentage).
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size != b.size or a.size == 0 or not (np.all(np.isfinite(a)) and
                                              np.all(np.isfinite(b))):
        return 0, "not comparable"
    if np.any(a <= 0) or np.any(b <= 0):
        if np.array_equal(a, b):
            return 0, "equal"
        return 0, "a zero metric (no ratio)"
    r = np.log(a / b)
    mean = float(np.mean(r))
    spread = float(np.std(r, ddof=1)) if r.size > 1 else float("inf")
    text = f"{math.expm1(mean) * 100:+.3g} %" + (
        f" ± {math.expm1(spread) * 100:.2g} %" if math.isfinite(spread) else ", one run")
    clear = (r.size > 1 and abs(mean) > SPREAD_FACTOR * spread
             and abs(mean) > math.log1p(MIN_RELATIVE_DIFFERENCE)
             and bool(np.all(np.sign(r) == np.sign(mean))))
    if not clear:
        return 0, text
    return (-1 if mean < 0 else 1), text


def compare(spec: Spec, base: Scenario, gamma_scales=(0.1, 1.0, 10.0),
            noise: dict | None = None, out_dir: Path | None = None,
            runs: int = DEFAULT_COMPARE_RUNS) -> Outcome:
    """DCARC vs ARC vs DRC with identical gains, with and without measurement noise.

    Parameters
    ----------
    spec : Spec
    base : Scenario
        The scenario each run starts from; run i uses the seed ``base.seed + i``.
    gamma_scales : sequence of float
        Factors on the spec's Γ for DCARC and ARC (DRC has Γ = 0).
    noise : dict, optional
        σ per measured state in the noisy runs (default 0.2 % of the last state's range).
    out_dir : Path, optional
        Where comparison.csv (one row per run), comparison.png and report.md go.
    runs : int
        Paired runs per law, Γ and noise setting; the verdict needs at least 2.

    Returns
    -------
    Outcome
        ``rows`` has one row per run, ``designs`` the design of each (law, Γ scale).
    """
    if spec.reference_envelope is not None and base.reference is None:
        raise source_map(spec).error(("reference", "envelope"), "the spec's reference is an "
                                     "envelope: compare needs a trajectory, and its runs "
                                     "bring none (simulate the spec's scenarios instead)")
    if noise is None:
        last = cast("list[str]", spec.plant.states)[-1]  # a validated spec lists them
        lo, hi = spec.domain[last]
        noise = {last: 2e-3 * (hi - lo)}
    gamma_scales = tuple(dict.fromkeys(float(g) for g in gamma_scales))  # each once
    ref, _ = law_design(spec, "dcarc", 1.0)
    laws = ["dcarc"] if spec.has_input_dynamics else ["dcarc", "arc"]
    variants = [(law, s) for law in laws for s in gamma_scales] + [("drc", 0.0)]
    notes = [NO_ARC_BACKSTEPPING] if spec.has_input_dynamics else []
    rows, results, designs = [], [], {}
    for law, scale in variants:
        d, extra = law_design(spec, law, scale if law != "drc" else 1.0, ref)
        designs[(law, scale)] = d
        notes += [f"{law.upper()}: {n}" for n in extra]
        differ = gain_differences(ref, d)
        if differ:
            notes.append(f"{law.upper()} at Γ × {scale:g} differs from DCARC in "
                         f"{', '.join(differ)}")
        for noisy in (False, True):
            for i in range(runs):
                seed = base.seed + i
                sc = base.model_copy(update={
                    "noise": noise if noisy else None, "seed": seed,
                    "name": f"{law}-g{scale:g}{'-noise' if noisy else ''}-s{seed}"})
                _, _, r = run_one(d, sc, 0, "c")
                r.signals = {}
                results.append(r)
                row = {"law": law, "gamma_scale": scale, "noise": noisy, "run": i,
                       "seed": seed}
                row.update({k: r.metrics[k] for k in SUMMARY_KEYS})
                row["passed"] = r.passed
                rows.append(row)
    text = comparison_text(spec, ref, rows, noise, runs, notes)
    files = []
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        with open(out_dir / "comparison.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        files.append(out_dir / "comparison.csv")
        files.append(plots.comparison_plot(summary_rows(rows), out_dir / "comparison.png"))
        (out_dir / "report.md").write_text(text + "\n![comparison](comparison.png)\n")
        files.append(out_dir / "report.md")
    return Outcome(results, files, text, rows, designs)


def _group(rows: list, law: str, scale: float, noisy: bool) -> list:
    return sorted((r for r in rows if r["law"] == law and r["gamma_scale"] == scale
                   and r["noise"] == noisy), key=lambda r: r["seed"])


def summary_rows(rows: list) -> list[dict]:
    """Mean and sample standard deviation over the runs of each (law, Γ, noise)."""
    out = []
    keys = sorted({(r["law"], r["gamma_scale"], r["noise"]) for r in rows},
                  key=lambda k: (["dcarc", "arc", "drc"].index(k[0]), k[1], k[2]))
    for law, scale, noisy in keys:
        sel = _group(rows, law, scale, noisy)
        row = {"law": law, "gamma_scale": scale, "noise": noisy, "runs": len(sel)}
        for k in SUMMARY_KEYS:
            v = np.array([r[k] for r in sel], dtype=float)
            row[k] = float(np.mean(v))
            row[k + "_sd"] = float(np.std(v, ddof=1)) if v.size > 1 else float("nan")
        row["passed"] = all(r["passed"] for r in sel)
        out.append(row)
    return out


def _headline(wins: int, losses: int, total: int, a: str, b: str) -> str:
    """"A did better" when A is clearly lower at more than half of the Γ values and B
    at none (and the other way round); else "no clear winner"."""
    if wins * 2 > total and losses == 0:
        return f"{a} did better"
    if losses * 2 > total and wins == 0:
        return f"{b} did better"
    return "no clear winner"


def comparison_text(spec: Spec, ref: Design, rows: list, noise: dict, runs: int,
                    notes: list[str]) -> str:
    """The comparison report: the rule, the table of means, the verdicts."""
    summ = summary_rows(rows)
    cols = ["law", "gamma_scale", "noise", "runs"] + SUMMARY_KEYS
    g = shared_gains(ref)
    k_s1 = g["k_s1"][0] if g["k_s1"][0] == g["k_s1"][1] else g["k_s1"]
    lines = [f"# Controller comparison: {spec.name}", "",
             f"Same plant, same gains (those of the DCARC design: k_s1 = {_fmt(k_s1)}, "
             f"k_ξ = {g['k_xi']:g}, ε = {g['epsilon']:g}, Q_ξ, k_0 and poles alike); only "
             "the law and Γ differ (ARC's regressor uses the measured state). Noise σ = "
             f"{noise} when on. {runs} paired run(s) per row (seeds differ: true θ, Δ and "
             "noise; the same for every law); the table shows means over the runs, "
             "θ̂ errors in units of the box width.", ""]
    lines += [f"Note: {n}." for n in notes] + ([""] if notes else [])
    lines += ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in summ:
        lines.append("| " + " | ".join(_fmt(r[c]) for c in cols) + " |")
    lines += ["", "## Verdict", "",
              f"Rule: per metric and Γ, r = ln(A/B) over the {runs} paired runs; A did "
              f"better when the mean of r is more than {SPREAD_FACTOR:g} × its standard "
              "deviation (the run-to-run spread), every run agrees in sign, and the "
              f"difference exceeds {MIN_RELATIVE_DIFFERENCE:.0%}; otherwise no clear "
              "winner. Differences are DCARC relative to the other law (geometric mean ± "
              "spread). A law did better overall when it is clearly lower at more than "
              "half of the Γ values and the other law at none.", ""]
    scales = sorted({r["gamma_scale"] for r in rows if r["law"] == "dcarc"})
    others = [o for o in ("arc", "drc") if any(r["law"] == o for r in rows)]
    for noisy in (False, True):
        for key, what in VERDICT_METRICS:
            for other in others:
                wins = losses = 0
                parts = []
                for s in scales:
                    a = [r[key] for r in _group(rows, "dcarc", s, noisy)]
                    b = [r[key] for r in _group(rows, other, s if other == "arc" else 0.0,
                                                noisy)]
                    v, diff = paired_verdict(a, b)
                    wins += v < 0
                    losses += v > 0
                    tag = {-1: "DCARC lower", 1: f"{other.upper()} lower",
                           0: "no clear winner"}[v]
                    parts.append(f"Γ × {s:g}: {tag} ({diff})")
                head = _headline(wins, losses, len(scales), "DCARC", other.upper())
                lines.append(f"- {'with' if noisy else 'without'} noise, {what}, DCARC vs "
                             f"{other.upper()}: {head} ({'; '.join(parts)})")
    noisy_rows = [r for r in summ if r["noise"]]
    best = min(noisy_rows, key=lambda r: r["rms_e1_after_transient"])
    rest = [r for r in noisy_rows if r is not best]
    line = (f"- lowest mean tracking error under noise: {best['law'].upper()} at Γ × "
            f"{best['gamma_scale']:g} (RMS e₁ {best['rms_e1_after_transient']:.4g})")
    if rest:
        second = min(rest, key=lambda r: r["rms_e1_after_transient"])
        v, diff = paired_verdict(
            [r["rms_e1_after_transient"] for r in _group(rows, best["law"],
                                                          best["gamma_scale"], True)],
            [r["rms_e1_after_transient"] for r in _group(rows, second["law"],
                                                          second["gamma_scale"], True)])
        tag = {-1: "clearly lower", 0: "no clear winner",
               1: "clearly higher in the paired runs"}[v]
        line += (f"; against the next, {second['law'].upper()} at Γ × "
                 f"{second['gamma_scale']:g}: {tag} ({diff})")
    lines.append(line)
    return "\n".join(lines) + "\n"
