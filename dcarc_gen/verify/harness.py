"""Verification harness: runs, Monte Carlo, controller comparison, report files.

What a user shows a reviewer: the generated C in closed loop against the true
plant, the Theorem 3 bound [38] checked along every run, DCARC against ARC and
DRC (theory §5, claims 3–4), and a Monte Carlo over random plants in the
spec's uncertainty set.
"""

from __future__ import annotations

import csv
import math
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dcarc_gen.design.pipeline import Design
from dcarc_gen.design.pipeline import design as make_design
from dcarc_gen.errors import SpecError
from dcarc_gen.spec.names import scenario_name_problem
from dcarc_gen.spec.scenario import Scenario
from dcarc_gen.spec.schema import Spec
from dcarc_gen.verify import plots, simulate
from dcarc_gen.verify.metrics import V_TOLERANCE, RunResult, evaluate
from dcarc_gen.verify.scenarios import resolve

SUMMARY_KEYS = ["max_abs_e1", "max_abs_e1_after_transient", "max_abs_e1_first_second",
                "iae_e1_first_second",
                "rms_e1_after_transient", "final_abs_e1", "max_abs_u", "rms_du",
                "theta_error_final", "theta_error_rms", "V_over_bound_max"]


def default_scenarios(d: Design) -> list[Scenario]:
    """A nominal run (random θ and Δ) and a Δ ≡ 0 run, when the spec names none."""
    width = np.diff(d.spec.domain[d.model.state_names[0]])[0]
    e0 = 0.02 * float(width)
    return [Scenario(name="nominal", theta="random", delta="random", duration=2.0,
                     initial_error=e0, seed=1),
            Scenario(name="no-delta", theta="random", delta=0.0, duration=10.0,
                     initial_error=e0, seed=2)]


@dataclass
class Outcome:
    """Results of a command, with the files written."""

    results: list
    files: list = field(default_factory=list)
    text: str = ""
    rows: list = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.results)


def run_one(d: Design, sc: Scenario, index: int = 0, backend: str = "c", lib=None):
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


def simulate_scenarios(d: Design, scenarios: list[Scenario], backend: str = "c",
                       out_dir: Path | None = None, plot: bool = True) -> Outcome:
    """Run each scenario once; write signals, plots and report.md into ``out_dir``."""
    stems = _file_stems(scenarios)  # before any run: a bad name must not cost a simulation
    results, files, lines = [], [], [f"# dcarc-gen verification: {d.name}", "",
                                     f"law {d.law}, T = {d.sample_time:g} s, backend {backend}, "
                                     f"λ_V = {d.lambda_V:.4g}, guaranteed final |e₁| ≤ "
                                     f"{d.e1_final_bound:.4g}", ""]
    for sc, stem in zip(scenarios, stems):
        rs, log, r = run_one(d, sc, 0, backend)  # the simulator is built and cached per Δ
        results.append(r)
        lines += [f"## {rs.name}: {'PASS' if r.passed else 'FAIL'}", "",
                  f"true θ = {np.array2string(rs.theta, precision=4)}, Δ = "
                  f"{'random family' if rs.delta_expr is None else rs.delta_expr}, "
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
    text = "\n".join(lines) + "\n"
    if out_dir is not None:
        (out_dir / "report.md").write_text(text)
        files.append(out_dir / "report.md")
    return Outcome(results, files, text)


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
                seed: int = 0, progress: bool = True, out_dir: Path | None = None) -> Outcome:
    """``runs`` random scenarios (θ uniform in Ω_θ, Δ from the δ-bounded family)."""
    lib = simulate.build_simulator(d, (None, None) if d.backstepping is not None else None)
    width = float(np.diff(d.spec.domain[d.model.state_names[0]])[0])
    rng = np.random.default_rng([seed, 104729])
    tasks = [(Scenario(name="mc", theta="random", delta="random", duration=duration,
                       initial_error=float(rng.uniform(0.0, 0.02 * width)),
                       seed=seed).model_dump_json(), i) for i in range(runs)]
    jobs = jobs or os.cpu_count() or 1
    results: list = [None] * runs
    bar = _progress(runs, progress)
    if jobs > 1 and runs > 1:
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
        files.append(plots.monte_carlo_plot(results, out_dir / "monte_carlo.png"))
        (out_dir / "report.md").write_text(text + "\n![histograms](monte_carlo.png)\n")
        files.append(out_dir / "report.md")
    return Outcome(results, files, text)


def monte_carlo_summary(d: Design, results: list) -> str:
    n = len(results)
    viol = sum(1 for r in results if r.checks["V_bound"][0] is False)
    invalid = sum(1 for r in results if not r.valid_scenario)
    failed = sum(1 for r in results if not r.passed)
    lines = [f"# Monte Carlo: {d.name}, {n} runs", "",
             f"- bound violations (V > {V_TOLERANCE} × [38]): {viol}",
             f"- runs failing any check: {failed}", f"- invalid scenarios: {invalid}", "",
             "| metric | median | 90 % | 99 % | worst |", "|---|---|---|---|---|"]
    for k in ("max_abs_e1_after_transient", "rms_e1_after_transient", "max_abs_u",
              "theta_error_final", "V_over_bound_max"):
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

def law_design(spec: Spec, law: str, gamma_scale: float) -> Design:
    """The same spec with another law and Γ scaled (DRC: Γ = 0)."""
    g = spec.controller.gamma
    if isinstance(g, dict):
        g = {k: v * gamma_scale for k, v in g.items()}
    elif isinstance(g, list):
        g = [v * gamma_scale for v in g]
    else:
        g = g * gamma_scale
    ctrl = spec.controller.model_copy(update={"law": law, "gamma": g})
    new = spec.model_copy(update={"controller": ctrl})
    new._source_map = spec._source_map
    return make_design(new)


def compare(spec: Spec, base: Scenario, gamma_scales=(0.1, 1.0, 10.0),
            noise: dict | None = None, out_dir: Path | None = None) -> Outcome:
    """DCARC vs ARC vs DRC on one scenario, with and without measurement noise."""
    if noise is None:
        last = spec.plant.states[-1]
        lo, hi = spec.domain[last]
        noise = {last: 2e-3 * (hi - lo)}
    rows, results = [], []
    variants = [("dcarc", s) for s in gamma_scales] + [("arc", s) for s in gamma_scales] + \
        [("drc", 1.0)]
    for law, scale in variants:
        d = law_design(spec, law, scale)
        for noisy in (False, True):
            sc = base.model_copy(update={"noise": noise if noisy else None,
                                         "name": f"{law}-g{scale:g}{'-noise' if noisy else ''}"})
            _, _, r = run_one(d, sc, 0, "c")
            r.signals = {}
            results.append(r)
            row = {"law": law, "gamma_scale": scale if law != "drc" else 0.0, "noise": noisy}
            row.update({k: r.metrics[k] for k in SUMMARY_KEYS})
            row["passed"] = r.passed
            rows.append(row)
    text = comparison_text(spec, rows, noise)
    files = []
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        with open(out_dir / "comparison.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        files.append(out_dir / "comparison.csv")
        files.append(plots.comparison_plot([r for r in rows if r["law"] != "drc"],
                                           out_dir / "comparison.png"))
        (out_dir / "report.md").write_text(text + "\n![comparison](comparison.png)\n")
        files.append(out_dir / "report.md")
    return Outcome(results, files, text, rows)


def comparison_text(spec: Spec, rows: list, noise: dict) -> str:
    cols = ["law", "gamma_scale", "noise"] + SUMMARY_KEYS
    lines = [f"# Controller comparison: {spec.name}", "",
             f"Same plant, same gains; noise σ = {noise} when on.", "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(r[c]) for c in cols) + " |")
    lines += ["", "## Verdict", ""]
    for noisy in (False, True):
        dc = {r["gamma_scale"]: r for r in rows if r["law"] == "dcarc" and r["noise"] == noisy}
        ar = {r["gamma_scale"]: r for r in rows if r["law"] == "arc" and r["noise"] == noisy}
        common = sorted(set(dc) & set(ar))
        for key, what in (("rms_e1_after_transient", "RMS tracking error after the transient"),
                          ("iae_e1_first_second", "transient (∫|e₁| over the first second)"),
                          ("theta_error_rms", "RMS parameter-estimate error"),
                          ("rms_du", "control chatter (RMS Δu)")):
            wins = losses = 0
            for g in common:
                a, b = dc[g][key], ar[g][key]
                if abs(a - b) <= 1e-3 * max(abs(a), abs(b)):
                    continue  # a tie within 0.1 %
                wins += a < b
                losses += a > b
            better = "DCARC" if wins > losses else ("ARC" if losses > wins else "neither")
            lines.append(f"- {'with' if noisy else 'without'} noise, {what}: {better} did "
                         f"better (DCARC lower at {wins}, ARC lower at {losses}, tied at "
                         f"{len(common) - wins - losses} of {len(common)} Γ values)")
    best = min((r for r in rows if r["noise"]), key=lambda r: r["rms_e1_after_transient"])
    lines.append(f"- best tracking under noise: {best['law'].upper()} at Γ × "
                 f"{best['gamma_scale']:g} (RMS e₁ {best['rms_e1_after_transient']:.4g})")
    return "\n".join(lines) + "\n"
