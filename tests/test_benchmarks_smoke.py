"""The benchmark script runs in a reduced smoke mode so that it cannot rot.

No timing is asserted: only that every section ran and produced finite numbers
(and that the baselines it times compute the same law, which run.py checks).
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _finite_numbers(obj):
    if isinstance(obj, dict):
        for v in obj.values():
            yield from _finite_numbers(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _finite_numbers(v)
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield obj


@pytest.mark.slow
def test_benchmark_smoke(tmp_path):
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run.py"), "--smoke",
                          "--out", str(tmp_path)], capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-4000:]
    data = json.loads((tmp_path / "results.json").read_text())
    for key in ("machine", "step_cost", "callgrind", "scaling", "harness", "footprint",
                "emulated", "tune"):
        assert key in data, key
    assert set(data["step_cost"]) >= {"linear_motor", "first_order"}
    lm = data["step_cost"]["linear_motor"]
    assert lm["c_ns"]["median"] > 0 and lm["hand_c_ns"]["median"] > 0
    assert "DCARC + table (step_k)" in data["callgrind"]
    # issue 15: the side-by-side ratios, the driver and the x86 figures beside the emulated
    for law in ("linear_motor", "expensive (trig)"):
        assert data["side_by_side"][law]["x86"]["ratio"]["median"] > 0
    assert data["driver"]["step_list_us"]["median"] > 0
    assert data["harness"]["substeps"] >= 1
    assert data["x86_step_k"]["linear_motor"]["median"] > 0
    assert data["tune"]["first_order"]["seconds"] > 0
    assert all(math.isfinite(v) for v in _finite_numbers(data))
    for f in ("results.md", "step_cost.png", "scaling.png"):
        assert (tmp_path / f).stat().st_size > 0
