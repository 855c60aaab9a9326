"""Issue 15: the cheap happy path of step / step_k keeps every status of the contract,
the projection clamp by plain comparisons is C's fmax/fmin, and the Python driver's fast
path and batch calls compute what one call at a time does."""

from __future__ import annotations

import itertools
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest

from dcarc_gen.codegen import build, status
from dcarc_gen.codegen.cprinter import DOUBLE, SINGLE, print_function
from dcarc_gen.codegen.render import plausibility_limits
from dcarc_gen.verify import simulate
from tests.helpers import ROOT, generate_into, import_wrapper

LM = ROOT / "examples" / "linear_motor.yaml"
ENV = ROOT / "examples" / "linear_motor_envelope.yaml"


# ------------------------------------------------------------------ the clamp

@pytest.mark.parametrize("prec", [DOUBLE, SINGLE], ids=["double", "single"])
def test_clamp_by_comparisons_is_c_fmax_fmin_and_proves_finiteness(prec, tmp_path):
    x = ca.SX.sym("x")
    lo, hi = -0.5, 2.0
    f = ca.Function("f", [x], [ca.fmin(ca.fmax(x, lo), hi), ca.fmax(x, lo),
                               ca.fmax(ca.fmin(x, hi), lo), ca.fmin(x * x, hi)],
                    ["x"], ["both", "below", "other_order", "above"])
    cf = print_function(f, "clamp", prec)
    body = "\n".join(cf.body)
    assert "fmax" not in body and "fmin" not in body
    # finite whatever x is: clamped on both sides, in either order; one side is not
    assert cf.finite_outputs == {("both", 0), ("other_order", 0)}
    real = prec.ctype
    fn = prec.suffix
    src = f"""#include <math.h>
#include <stdio.h>
{cf.signature(real)}
{{
{chr(10).join('    ' + ln for ln in cf.body)}
}}
int main(void) {{
    const {real} xs[] = {{ NAN, -NAN, INFINITY, -INFINITY, -1e30{fn}, -0.5{fn}, 0.3{fn},
                           2.0{fn}, 1e30{fn}, -0.0{fn} }};
    int i, bad = 0;
    for (i = 0; i < (int)(sizeof xs / sizeof xs[0]); ++i) {{
        {real} b, l, o, a;
        clamp(&xs[i], &b, &l, &o, &a);
        bad |= b != fmin{fn}(fmax{fn}(xs[i], -0.5{fn}), 2.0{fn});
        bad |= (l != fmax{fn}(xs[i], -0.5{fn})) && !(isnan(l) && isnan(fmax{fn}(xs[i], -0.5{fn})));
        bad |= o != fmax{fn}(fmin{fn}(xs[i], 2.0{fn}), -0.5{fn});
        bad |= !isfinite(b) || !isfinite(o);
        printf("%g %g %g\\n", (double)b, (double)l, (double)o);
    }}
    return bad;
}}
"""
    (tmp_path / "m.c").write_text(src)
    build.run(["gcc", "-std=c99", "-O2", tmp_path / "m.c", "-lm", "-o", tmp_path / "m"])
    res = subprocess.run([str(tmp_path / "m")], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout
    first = res.stdout.split("\n")[0].split()
    assert first == ["-0.5", "-0.5", "2"]  # NaN becomes the first bound it meets, as in C


@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None, reason="no arm-none-eabi-gcc")
@pytest.mark.parametrize("prec", ["single", "double"])
def test_no_newlib_fmax_fmin_on_cortex_m4(prec, tmp_path):
    _, folder = generate_into(LM, tmp_path, prec)
    objs = []
    for src in sorted(folder.glob("*.c")):
        obj = tmp_path / (src.name + ".o")
        subprocess.run(["arm-none-eabi-gcc", "-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16",
                        "-mfloat-abi=hard", "-O2", "-std=c99", f"-I{folder}", "-c", str(src),
                        "-o", str(obj)], check=True, capture_output=True, text=True)
        objs.append(str(obj))
    und = set(subprocess.run(["arm-none-eabi-nm", "-u", *objs], check=True, capture_output=True,
                             text=True).stdout.split())
    assert not und & {"fmaxf", "fminf", "fmax", "fmin", "__fpclassifyf", "__fpclassifyd"}
    assert "tanhf" in und if prec == "single" else "tanh" in und  # the law's own maths


# ------------------------------------------------------------------ statuses

def _values(limit_lo, limit_hi, dom_lo, dom_hi):
    """Per input: the values that probe each comparison (NaN, ±Inf, the limits exactly and
    one ulp beyond, the domain bounds, inside)."""
    return [np.nan, np.inf, -np.inf, limit_hi, np.nextafter(limit_hi, np.inf), limit_lo,
            np.nextafter(limit_lo, -np.inf), dom_hi, np.nextafter(dom_hi, np.inf),
            0.5 * (dom_lo + dom_hi)]


def test_one_comparison_per_input_keeps_every_status_of_the_contract(tmp_path):
    """Every combination of a probing value in one input and another in a second input (t,
    x, yd): status, u and flags of the C step are those of the Python controller, which
    checks NaN/Inf first, then the plausibility limits, then the domain, one by one."""
    d, folder = generate_into(LM, tmp_path, "double")
    mod = import_wrapper(folder)
    c, p = mod.Controller(), simulate.PythonController(d)
    lim = plausibility_limits(d)
    names = list(d.model.state_names)
    yd0 = np.array(c.reference(0.1), dtype=float)
    x0 = yd0[: d.nx].copy()
    assert c.init(x0, yd0) is None and p.init(x0, yd0) == status.OK
    probes = [("t", 0, _values(-1e300, 1e300, 0.0, d.spec.time_window()[1]))]
    for i, n in enumerate(names):
        lo, hi = d.spec.domain[n]
        probes.append(("x", i, _values(lim.x_lo[i], lim.x_hi[i], lo, hi)))
    for i, a in enumerate(lim.yd_abs):
        probes.append(("yd", i, _values(-a, a, -0.5 * a, 0.5 * a)))
    seen = set()
    for (w1, i1, v1s), (w2, i2, v2s) in itertools.combinations(probes, 2):
        for v1, v2 in itertools.product(v1s, v2s):
            args = {"t": np.array([0.1]), "x": x0.copy(), "yd": yd0.copy()}
            args[w1][i1] = v1
            args[w2][i2] = v2
            c.resync()
            p.resync()
            code_p, u_p = p.step(args["t"][0], args["x"], args["yd"])
            try:
                u_c, code_c = c.step(args["t"][0], args["x"], args["yd"]), status.OK
            except mod.DcarcError as exc:
                u_c, code_c = float(c._u.value), exc.code
            where = (w1, i1, v1, w2, i2, v2)
            assert code_c == code_p, where
            assert u_c == pytest.approx(u_p, rel=1e-12, abs=1e-12), where
            assert c.flags == p.flags and c.steps == p.steps, where
            seen.add(code_c)
    assert seen == {status.OK, status.ERR_INPUT, status.ERR_IMPLAUSIBLE}


def test_rate_check_fast_path_agrees_at_the_allowance(tmp_path):
    """One sample's allowance exactly and one ulp beyond; twice the allowance after one
    and after two samples (the slow path): C and Python alike."""
    d, folder = generate_into(LM, tmp_path, "double", rate_check=True)
    mod = import_wrapper(folder)
    c, p = mod.Controller(), simulate.PythonController(d)
    dx = float(np.asarray(d.sensor_steps)[0])
    assert dx > 0
    T = d.sample_time
    yd = np.array(c.reference(0.0), dtype=float)
    x = yd[: d.nx].copy()
    cases = [(1, dx), (1, np.nextafter(dx, np.inf) * (1 + 1e-12)), (2, 2 * dx * 0.999),
             (2, 2 * dx * 1.001), (1, 2 * dx)]
    for samples, jump in cases:
        for side in (c, p):
            side.init(x, yd)
        code_p, _ = p.step(0.0, x, yd)
        c.step(0.0, x, yd)
        x2 = x.copy()
        x2[0] += jump
        code_p, _ = p.step(samples * T, x2, yd)
        try:
            c.step(samples * T, x2, yd)
            code_c = status.OK
        except mod.DcarcError as exc:
            code_c = exc.code
        assert code_c == code_p, (samples, jump)
    assert code_p == status.ERR_IMPLAUSIBLE  # the last case is refused


# ------------------------------------------------------------------ the driver

def test_driver_fast_path_takes_every_input_form_and_keeps_its_errors(tmp_path):
    _, folder = generate_into(LM, tmp_path, "double")
    mod = import_wrapper(folder)
    yd = np.array(mod.Controller().reference(0.2))
    x = yd[:2] + 0.01
    us = []
    for form in (lambda a: a, list, tuple, lambda a: a.reshape(-1, 1),
                 lambda a: [np.float64(v) for v in a]):
        c = mod.Controller()
        c.init(x, yd)
        us.append(c.step(0.2, form(x), form(yd)))
    assert all(u == us[0] for u in us)
    c = mod.Controller()
    c.init(x, yd)
    for bad in ([0.0], [0.0, 0.0, 0.0], "ab", 1.0):
        with pytest.raises((ValueError, TypeError)):
            c.step(0.2, bad, yd)
    with pytest.raises(ValueError, match="x: expected 2 values"):
        c.step(0.2, [0.0, 0.0, 0.0], yd)
    assert c.steps == 0
    c.state = mod.State()          # a fresh struct: the driver follows it
    with pytest.raises(mod.DcarcError) as err:
        c.step(0.2, x, yd)
    assert err.value.code == status.ERR_UNINIT


def _trajectory(mod, n):
    c = mod.Controller()
    T = mod.SAMPLE_TIME
    ks = np.arange(1, n + 1)
    yds = np.array([c.reference(k * T) for k in ks])
    return ks, ks * T, yds[:, : mod.NX] + 0.01, yds, np.array(c.reference(0.0))


def test_batch_calls_are_the_calls_one_by_one(tmp_path):
    _, folder = generate_into(LM, tmp_path, "double", rate_check=True)
    mod = import_wrapper(folder)
    ks, ts, xs, yds, yd0 = _trajectory(mod, 300)
    xs[100, 1] = np.nan          # a sensor fault: ERR_INPUT, the state unchanged
    xs[200, 0] += 1.0            # a glitch: ERR_IMPLAUSIBLE (rate)
    a, b = mod.Controller(), mod.Controller()
    for api, args in (("step", (ts, xs, yds)), ("step_k", (ks, xs))):
        a.init(xs[0], yd0)
        b.init(xs[0], yd0)
        u, codes = getattr(a, api + "_batch")(*args, stop_on_error=False)
        want_u, want_codes = [], []
        for i in range(len(ks)):
            try:
                want_u.append(getattr(b, api)(*(v[i] if j else int(v[i]) if api == "step_k"
                                                else v[i] for j, v in enumerate(args))))
                want_codes.append(0)
            except mod.DcarcError as exc:
                want_u.append(float(b._u.value))
                want_codes.append(exc.code)
        assert np.array_equal(codes, want_codes) and np.array_equal(u, want_u), api
        assert codes[100] == status.ERR_INPUT and codes[200] == status.ERR_IMPLAUSIBLE
        assert bytes(a.state) == bytes(b.state), api
        # stop at the first error: raised with its row, the rows before it done
        a.init(xs[0], yd0)
        with pytest.raises(mod.DcarcError) as err:
            getattr(a, api + "_batch")(*args)
        assert err.value.index == 100 and err.value.code == status.ERR_INPUT
        assert np.array_equal(err.value.u_done, want_u[:100]) and a.steps == 100
    with pytest.raises(ValueError):
        a.step_batch(ts, xs[:-1], yds)
    with pytest.raises(ValueError):
        a.step_k_batch(-ks, xs)


def test_batch_without_the_helper_source_falls_back_to_calls(tmp_path):
    _, folder = generate_into(LM, tmp_path, "double")
    mod = import_wrapper(folder)
    lib = tmp_path / "libplain.so"
    build.run(["gcc", "-std=c99", "-O2", "-fPIC", "-shared", "-o", lib,
               *[folder / s for s in mod.SOURCES], "-lm"])
    ks, ts, xs, yds, yd0 = _trajectory(mod, 50)
    plain, full = mod.Controller(lib_path=lib), mod.Controller()
    assert not plain._batch and set(full._batch) == {"step", "step_k"}
    for c in (plain, full):
        c.init(xs[0], yd0)
    assert np.array_equal(plain.step_k_batch(ks, xs), full.step_k_batch(ks, xs))


def test_envelope_batch_step_k_takes_yd(tmp_path):
    _, folder = generate_into(ENV, tmp_path, "double")
    mod = import_wrapper(folder)
    c, one = mod.Controller(), mod.Controller()
    ks = np.arange(0, 200)
    yds = np.array([c.reference(k * mod.SAMPLE_TIME) for k in ks])
    xs = yds[:, : mod.NX] + 0.001
    for side in (c, one):
        side.init(xs[0], yds[0])
    u = c.step_k_batch(ks, xs, yds)
    want = [one.step_k(int(k), xs[i], yds[i]) for i, k in enumerate(ks)]
    assert np.array_equal(u, want)
    with pytest.raises(ValueError, match="yd"):
        c.step_k_batch(ks, xs)
