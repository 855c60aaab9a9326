"""Anti-wind-up (issue: a jammed axis winds x_c up without bound): the generated step
clamps x_c to the box the design derives, the command after a 60 s jam stays within
the bound the report states, and the clamp never acts on a nominal run."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest
from helpers import EXAMPLES, IDS, base_spec, design_for, design_of

from dcarc_gen.codegen import CConfig, generate
from dcarc_gen.design.anti_windup import XC_LIMIT_MARGIN, max_quadratic_on_box

TOI = EXAMPLES[IDS.index("third_order_integral")]

JAM = r"""
#include <math.h>
#include <stdio.h>
#include "dcarc_NAME.h"
/* jam x1 at X1 for JAM_S seconds, then follow the reference exactly for 1 s */
int main(void) {
    dcarc_NAME_state s;
    dcarc_real yd[DCARC_UNAME_NYD], x[DCARC_UNAME_NX], u = 0;
    double T = DCARC_UNAME_SAMPLE_TIME, xc_max = 0, u_jam = 0, u_after = 0;
    long k, n_jam = (long)(JAM_S / T + 0.5), n_all = n_jam + (long)(1.0 / T);
    dcarc_NAME_reference(0, yd);
    for (int i = 0; i < DCARC_UNAME_NX; ++i) x[i] = yd[i];
    if (dcarc_NAME_init(&s, x, yd)) return 2;
    for (k = 0; k < n_all; ++k) {
        double t = k * T;
        dcarc_NAME_reference((dcarc_real)t, yd);
        for (int i = 0; i < DCARC_UNAME_NX; ++i) x[i] = yd[i];
        if (k < n_jam) { x[0] = X1; for (int i = 1; i < DCARC_UNAME_NX; ++i) x[i] = 0; }
        int code = dcarc_NAME_step(&s, (dcarc_real)t, x, yd, &u);
        /* the jump to the jammed reading and back is a glitch until the rate check's
           allowance covers it (then the reading is taken): refused samples are fine */
        if (code != DCARC_UNAME_OK && code != DCARC_UNAME_ERR_IMPLAUSIBLE) return 3;
        for (int j = 0; j < DCARC_UNAME_NC; ++j)
            if (fabs(s.xc[j]) > xc_max) xc_max = fabs(s.xc[j]);
        if (k < n_jam) { if (fabs(u) > u_jam) u_jam = fabs(u); }
        else if (fabs(u) > u_after) u_after = fabs(u);
    }
    printf("%.17g %.17g %.17g\n", xc_max, u_jam, u_after);
    return 0;
}
"""


def _jam(tmp_path, d, spec_path, x1, seconds):
    folder = generate(d, spec_path.read_bytes(), tmp_path / "out", CConfig())
    name = d.name
    src = (JAM.replace("UNAME", name.upper()).replace("NAME", name)
           .replace("X1", repr(float(x1)))
           .replace("JAM_S", repr(float(seconds))))
    (folder / "jam.c").write_text(src)
    cs = sorted(str(p) for p in folder.glob("*.c") if p.name not in ("sim.c",))
    exe = folder / "jam"
    subprocess.run(["gcc", "-std=c99", "-O2", "-I", str(folder), *cs, "-o", str(exe), "-lm"],
                   check=True, capture_output=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    return [float(v) for v in out.split()]


@pytest.mark.parametrize("seconds", [5.0, pytest.param(60.0, marks=pytest.mark.slow)])
def test_jammed_axis_then_release_stays_within_the_stated_bound(tmp_path, seconds):
    d = design_for(str(TOI))
    aw = d.anti_windup
    assert aw is not None
    xc_max, u_jam, u_after = _jam(tmp_path, d, TOI, 0.8, seconds)
    assert xc_max <= aw.box.max() * (1 + 1e-12)     # the clamp holds x_c
    assert xc_max >= 0.99 * aw.box.max()            # and it was needed: x_c reached it
    assert max(u_jam, u_after) <= aw.u_bound        # the README's figure bounds |u|


def test_without_the_clamp_x_c_winds_up(tmp_path):
    """The same jam with xc_limit: none: x_c passes the box (the clamp is what stops it)."""
    import copy

    from ruamel.yaml import YAML

    data = YAML(typ="safe").load(TOI.read_text())
    data = copy.deepcopy(data)
    data["controller"]["xc_limit"] = "none"
    data["name"] = "toi_free"
    d = design_of(data)
    assert d.anti_windup is None
    spec = tmp_path / "toi_free.yaml"
    from helpers import to_yaml
    spec.write_text(to_yaml(data))
    xc_max, _, _ = _jam(tmp_path, d, spec, 0.8, 5.0)
    assert xc_max > 3 * design_for(str(TOI)).anti_windup.box.max()


def test_box_formula_against_an_independent_computation():
    """box = margin·√(2 V (P⁻¹)_ii), V = max(V(0) over the domain-width box, ε/λ_V):
    V(0) recomputed by sampling the box's vertices and interior."""
    d = design_of(base_spec(n=2, compensator="integral"))
    lin = d.lin
    w = np.array([2.0, 2.0])                       # the domain widths of base_spec
    Ccn = lin.C_c.ravel()
    rng = np.random.default_rng(1)
    E = np.vstack([rng.uniform(-1, 1, (2000, 2)) * w,
                   np.array([[a, b] for a in (-1, 1) for b in (-1, 1)]) * w])
    xc0 = np.outer(E @ lin.L_xi, -Ccn / (Ccn @ Ccn))
    X = np.hstack([xc0, E[:, :1]])
    V0 = 0.5 * np.einsum("ki,ij,kj->k", X, lin.P_xi, X).max()
    lam = min(lin.lambda_V_x, 2 * d.spec.controller.k_xi)
    V = max(V0, d.spec.controller.epsilon / lam)
    expect = XC_LIMIT_MARGIN * np.sqrt(2 * V * np.diag(np.linalg.inv(lin.P_xi))[:1])
    assert np.allclose(d.anti_windup.box, expect, rtol=1e-9)
    Q = np.array([[2.0, -1.0], [-1.0, 3.0]])
    assert max_quadratic_on_box(Q, np.array([1.0, 2.0])) == pytest.approx(2 + 4 + 12)


def test_nominal_runs_never_touch_the_clamp(shared_sim_cache):
    """On the example's own scenarios x_c stays well inside the box (the clamp is inactive
    where the theorem applies)."""
    from dcarc_gen.verify.harness import default_scenarios
    from dcarc_gen.verify.scenarios import resolve
    from dcarc_gen.verify.simulate import run_c

    d = design_for(str(TOI))
    sc = default_scenarios(d)[0].model_copy(update={"duration": 2.0})
    log = run_c(d, resolve(sc, d, 0))
    assert np.abs(log.xc).max() < d.anti_windup.box.max() / XC_LIMIT_MARGIN
