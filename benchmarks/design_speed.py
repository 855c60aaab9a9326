#!/usr/bin/env python3
"""Design speed before and after the law-pipeline redesign, side by side.

Measures, in one run on one machine, the previous code (default commit
``347d726``, installed into a scratch virtual environment) against the current
working tree (the base interpreter, which has it installed editable):

- end-to-end wall time of ``dcarc-gen check linear_motor`` and
  ``dcarc-gen check pendulum_actuator`` (one warm-up, then ``--repeats`` runs
  interleaved old/new; median and min; ratio old/new of the medians);
- in-process time of ``design(load_spec(example_path(NAME)))`` alone for four
  examples (one process per tree and example, interleaved old/new; after a
  ``first_order`` warm-up; median of 5);
- wall time of ``python -c "import dcarc_gen.design"`` (median of repeats);
- where the rest goes: ``python -X importtime -m dcarc_gen check linear_motor``
  in the current tree, self times summed by top-level package.

Run from anywhere::

    python benchmarks/design_speed.py              # full; rewrites the BENCHMARKS.md section
    python benchmarks/design_speed.py --smoke      # 1 repeat, linear_motor only
    python benchmarks/design_speed.py --venv /tmp/oldvenv --old /tmp/oldtree

Writes ``benchmarks/results/design_speed.json`` (raw timings, medians, ratios,
commits, Python version, cores, load, date) and ``design_speed.md`` (the table).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import shutil
import site
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results"
START, END = "<!-- design-speed:start -->", "<!-- design-speed:end -->"
HEADING = "## Design speed: before and after the law-pipeline redesign"
LOAD: list[float] = []  # 1-min load average after each timed command
CHECKS = ["linear_motor", "pendulum_actuator"]
DESIGNS = ["linear_motor", "pendulum_actuator", "third_order_integral", "linear_motor_force"]
INPROC = r"""
import json, sys, time
from dcarc_gen.spec import load_spec
from dcarc_gen.resources import example_path
from dcarc_gen.design import design
design(load_spec(example_path("first_order")))
out = {}
for name in sys.argv[2:]:
    ts = []
    for _ in range(int(sys.argv[1])):
        t = time.perf_counter()
        design(load_spec(example_path(name)))
        ts.append(time.perf_counter() - t)
    out[name] = ts
print(json.dumps(out))
"""


def run(cmd, cwd, check=True):
    """Run ``cmd`` in ``cwd``, return the completed process (text output captured)."""
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if check and p.returncode != 0:
        what = " ".join(map(str, cmd))
        raise SystemExit(f"failed ({p.returncode}): {what}\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return p


def git_rev(tree):
    """Full commit id of ``tree`` plus '+dirty' if its working tree has changes."""
    rev = run(["git", "-C", tree, "rev-parse", "HEAD"], tree).stdout.strip()
    dirty = run(["git", "-C", tree, "status", "--porcelain"], tree).stdout.strip()
    return rev + ("+dirty" if dirty else "")


def make_venv(venv: Path, old: Path, cwd: Path) -> Path:
    """Create (or reuse) ``venv`` with the old tree installed; return its python."""
    py = venv / "bin" / "python"
    if not py.exists():
        run([sys.executable, "-m", "venv", "--system-site-packages", venv], cwd)
        # --system-site-packages shows the base interpreter's packages only: run from a
        # venv, add this interpreter's site-packages (plain paths: their .pth files, such
        # as an editable install of the current tree, are not run)
        purelib = run([py, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                      cwd).stdout.strip()
        outer = [p for p in site.getsitepackages() if Path(p).is_dir()]
        Path(purelib, "_outer_site.pth").write_text("\n".join(outer) + "\n")
    pip = [py, "-m", "pip", "install", "-q", "--no-deps", "--force-reinstall"]
    if run(pip + ["--no-build-isolation", old], cwd, check=False).returncode != 0:
        print("--no-build-isolation failed; retrying with build isolation", file=sys.stderr)
        run(pip + [old], cwd)
    return py


def where_imported(py, cwd) -> Path:
    """The ``dcarc_gen/__init__.py`` that ``py`` imports when started in ``cwd``."""
    return Path(py_print(py, cwd, "import dcarc_gen; print(dcarc_gen.__file__)")).resolve()


def py_print(py, cwd, code) -> str:
    """What ``py -c code`` prints in ``cwd``, stripped."""
    return run([py, "-c", code], cwd).stdout.strip()


def wall(cmd, cwd) -> float:
    """Wall time [s] of one run of ``cmd``; exit status 0 required."""
    t = time.perf_counter()
    run(cmd, cwd)
    LOAD.append(os.getloadavg()[0])
    return time.perf_counter() - t


def stats(ts):
    """Median and min [ms] of a list of times in seconds."""
    return {"median_ms": 1e3 * float(np.median(ts)), "min_ms": 1e3 * float(np.min(ts)),
            "raw_s": list(ts)}


def importtime(py, cwd, top=5):
    """Sum ``-X importtime`` self times by top-level package for ``check linear_motor``."""
    err = run([py, "-X", "importtime", "-m", "dcarc_gen", "check", "linear_motor"], cwd).stderr
    by = defaultdict(int)
    for m in re.finditer(r"^import time:\s+(\d+) \|\s+\d+ \|\s+(\S.*)$", err, re.M):
        by[m.group(2).strip().split(".")[0]] += int(m.group(1))
    ranked = sorted(by.items(), key=lambda kv: -kv[1])
    return {"total_ms": sum(by.values()) / 1e3, "top": [[k, v / 1e3] for k, v in ranked[:top]],
            "all_ms": {k: v / 1e3 for k, v in ranked}}


def measure(a):
    """Run every measurement; return the results dict."""
    tmp = Path(tempfile.mkdtemp(prefix="design_speed_"))
    neutral = tmp / "cwd"
    neutral.mkdir()
    worktree, load0 = None, os.getloadavg()
    if a.old:
        old = Path(a.old).resolve()
    else:
        old = worktree = tmp / "old"
        run(["git", "-C", ROOT, "worktree", "add", "--detach", old, a.old_rev], ROOT)
    try:
        venv = Path(a.venv).resolve() if a.venv else tmp / "venv"
        old_py = make_venv(venv, old, neutral)
        purelib = "import sysconfig; print(sysconfig.get_paths()['purelib'])"
        sp = Path(py_print(old_py, neutral, purelib)).resolve()
        f_old, f_new = where_imported(old_py, neutral), where_imported(sys.executable, ROOT)
        if not f_old.is_relative_to(sp) or f_old.is_relative_to(ROOT / "dcarc_gen"):
            raise SystemExit(f"the old venv imports {f_old}, not its site-packages {sp}")
        if not f_new.is_relative_to(ROOT / "dcarc_gen"):
            raise SystemExit(f"the base interpreter imports {f_new}, not the tree at {ROOT}")
        envs = {"old": (old_py, neutral), "new": (sys.executable, ROOT)}
        checks, designs = CHECKS[: 1 if a.smoke else 2], DESIGNS[: 1 if a.smoke else 4]
        e2e = {k: {n: [] for n in checks} for k in envs}
        for n in checks:
            for py, cwd in envs.values():
                wall([py, "-m", "dcarc_gen", "check", n], cwd)  # warm-up
            for _ in range(a.repeats):
                for k, (py, cwd) in envs.items():
                    e2e[k][n].append(wall([py, "-m", "dcarc_gen", "check", n], cwd))
        inproc, nrep = {k: {} for k in envs}, 1 if a.smoke else 5
        for n in designs:  # one process per (tree, example), interleaved old/new
            for k, (py, cwd) in envs.items():
                lines = run([py, "-c", INPROC, str(nrep), n], cwd).stdout.strip().splitlines()
                inproc[k].update(json.loads(lines[-1]))
        imp = {k: [] for k in envs}
        start = {k: [] for k in envs}
        for _ in range(a.repeats):
            for k, (py, cwd) in envs.items():
                imp[k].append(wall([py, "-c", "import dcarc_gen.design"], cwd))
                start[k].append(wall([py, "-c", "pass"], cwd))
        imports = importtime(sys.executable, ROOT)
        commits = {"old": git_rev(old), "new": git_rev(ROOT)}
    finally:
        if worktree is not None:
            run(["git", "-C", ROOT, "worktree", "remove", "--force", worktree], ROOT, check=False)
        shutil.rmtree(tmp, ignore_errors=True)
    rows = [(f"`check {n}` (end to end)", e2e["old"][n], e2e["new"][n]) for n in checks]
    rows += [(f"`design` {n} (in process)", inproc["old"][n], inproc["new"][n]) for n in designs]
    rows.append(("`import dcarc_gen.design` (process)", imp["old"], imp["new"]))
    rows.append(("`python -c pass` (start-up, reference)", start["old"], start["new"]))
    table = []
    for w, o, n in rows:
        o, n = stats(o), stats(n)
        table.append({"what": w, "old": o, "new": n, "ratio": o["median_ms"] / n["median_ms"]})
    return {"date": datetime.datetime.now().isoformat(timespec="seconds"),
            "mode": "smoke" if a.smoke else "full", "repeats": a.repeats, "design_repeats": nrep,
            "commits": commits, "old_tree": str(old), "old_venv": str(venv),
            "python": platform.python_version(), "nproc": os.cpu_count(),
            "nproc_available": len(os.sched_getaffinity(0)), "loadavg_start": load0,
            "loadavg_end": os.getloadavg(), "loadavg_max": max(LOAD),
            "platform": platform.platform(), "table": table, "importtime_new": imports}


def markdown(r) -> str:
    """The results table plus a one-line header of the run."""
    c = r["commits"]
    new = c["new"][:7] + ("+dirty" if "dirty" in c["new"] else "")
    load = f"{r['loadavg_start'][0]:.2f}→{r['loadavg_end'][0]:.2f} (max {r['loadavg_max']:.2f})"
    lines = [f"Old `{c['old'][:7]}` (scratch venv) vs new `{new}` (working tree); "
             f"Python {r['python']}, {r['nproc']} cores, 1-min load {load}; {r['date'][:10]}; "
             f"mode {r['mode']}, {r['repeats']} repeats (design: {r['design_repeats']}).", "",
             "| measurement | old median [ms] | old min [ms] | new median [ms] | new min [ms] "
             "| old/new |", "|---|---|---|---|---|---|"]
    for t in r["table"]:
        o, n = t["old"], t["new"]
        lines.append(f"| {t['what']} | {o['median_ms']:.1f} | {o['min_ms']:.1f} "
                     f"| {n['median_ms']:.1f} | {n['min_ms']:.1f} | {t['ratio']:.2f}× |")
    return "\n".join(lines) + "\n"


def paragraph(r) -> str:
    """What dominates the remaining end-to-end time of ``check linear_motor`` (new tree)."""
    t = {x["what"]: x for x in r["table"]}
    e2e = t["`check linear_motor` (end to end)"]["new"]["median_ms"]
    des = t["`design` linear_motor (in process)"]["new"]["median_ms"]
    boot = t["`python -c pass` (start-up, reference)"]["new"]["median_ms"]
    imp = r["importtime_new"]
    top = ", ".join(f"{k} {v:.0f} ms" for k, v in imp["top"])
    rest = e2e - imp["total_ms"] - des
    tail = (f"the remaining ~{rest:.0f} ms (cold first design, spec loading, the report, "
            "teardown) is not broken down here" if rest > 0.05 * e2e else
            "imports and the design account for all of it within the instrumentation's overhead")
    return (f"What is left of `check linear_motor` ({e2e:.0f} ms end to end, new tree) is "
            f"mostly imports: `python -X importtime -m dcarc_gen check linear_motor` sums to "
            f"{imp['total_ms']:.0f} ms of self time (inflated a little by the instrumentation; "
            f"start-up imports included), the top five top-level packages being {top}. The "
            f"design itself takes {des:.0f} ms in process after a warm-up and a bare "
            f"`python -c pass` {boot:.0f} ms; {tail}.\n")


def update_benchmarks(md: str) -> None:
    """Insert or replace the marked section of BENCHMARKS.md (the rest is left alone)."""
    path = ROOT / "BENCHMARKS.md"
    text = path.read_text()
    block = f"{START}\n{md}{END}"
    if START in text and END in text:
        text = text[: text.index(START)] + block + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + f"\n\n{HEADING}\n\n{block}\n"
    path.write_text(text)


def main() -> None:
    """Parse arguments, measure, print and write the results."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", help="old source tree (default: git worktree of --old-rev in temp)")
    ap.add_argument("--old-rev", default="347d726", help="old revision (default 347d726)")
    ap.add_argument("--venv", help="venv for the old tree (created if missing; default: temp)")
    ap.add_argument("--repeats", type=int, default=7, help="timed runs per command (default 7)")
    ap.add_argument("--smoke", action="store_true",
                    help="1 repeat, linear_motor only, BENCHMARKS.md untouched")
    ap.add_argument("--out", default=str(OUT), help="results folder (default benchmarks/results)")
    a = ap.parse_args()
    if a.smoke:
        a.repeats = 1
    r = measure(a)
    md = markdown(r)
    r["remaining_time"] = paragraph(r)
    print(md + "\n" + r["remaining_time"])
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "design_speed.json").write_text(json.dumps(r, indent=1) + "\n")
    (out / "design_speed.md").write_text(md + "\n" + r["remaining_time"])
    if not a.smoke:
        update_benchmarks(md + "\n" + r["remaining_time"])


if __name__ == "__main__":
    main()
