"""Issue 15: u's finiteness check of step / step_k is left out only where interval
arithmetic proves u finite for every input a successful call can have; the proof's
enclosures hold the values CasADi computes, and the controllers it covers give a finite u
at the corners of that input box (and at random points inside), while a law that may
divide by zero there keeps the check and refuses such an input."""

from __future__ import annotations

import ctypes
import subprocess

import casadi as ca
import numpy as np
import pytest

from dcarc_gen.codegen import build, checks, status
from dcarc_gen.codegen.cprinter import prepare
from dcarc_gen.codegen.render import kernel_sources, plausibility_limits
from dcarc_gen.design.intervals import IntervalProgram
from tests.helpers import ROOT, generate_into, import_wrapper

LM = ROOT / "examples" / "linear_motor.yaml"
EXPENSIVE = ROOT / "benchmarks" / "expensive_regressor.yaml"
INTEGRAL = ROOT / "examples" / "third_order_integral.yaml"


def _pole_spec(tmp_path):
    """linear_motor with 1/(x1 + 1) in the regressor: finite over the domain, but its
    plausibility limits (|y_d| <= 2) reach y_d = -1, where the law divides by zero."""
    text = LM.read_text().replace('dynamics: "-b*x2 - fc*tanh(x2/0.5) - d"',
                                  'dynamics: "-b*x2/(x1 + 1.0) - fc*tanh(x2/0.5) - d"')
    text = text.replace("name: linear_motor", "name: pole_motor")
    assert "x1 + 1.0" in text
    path = tmp_path / "pole_motor.yaml"
    path.write_text(text)
    return path


def test_finite_everywhere_follows_the_operations():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    f = ca.Function("f", [x, y], [1 / x + y, ca.sqrt(x), x * 1e200 * y],
                    ["x", "y"], ["inv", "root", "big"])
    prog = IntervalProgram.of_function(f, "inv")
    assert prog.finite_everywhere({"x_0": (0.5, 1.0), "y_0": (-1.0, 1.0)})
    assert not prog.finite_everywhere({"x_0": (-1.0, 1.0), "y_0": (0.0, 0.0)})  # 1/0
    root = IntervalProgram.of_function(f, "root")
    assert root.finite_everywhere({"x_0": (0.0, 4.0), "y_0": (0.0, 0.0)})
    assert not root.finite_everywhere({"x_0": (-1.0, 4.0), "y_0": (0.0, 0.0)})  # sqrt(< 0)
    big = IntervalProgram.of_function(f, "big")
    assert big.finite_everywhere({"x_0": (0.0, 0.0), "y_0": (1e200, 1e200)})
    assert not big.finite_everywhere({"x_0": (1e-10, 1.0), "y_0": (1e200, 1e200)})  # overflow
    # the slice of one output does not read the others' inputs
    assert root.depends == ("x_0",) and prog.depends == ("x_0", "y_0")


def test_enclosure_of_the_printed_law_holds_casadi_values():
    """The program over prepare(control)'s own instruction list encloses u at random
    points of the box, and agrees with the program built from the expression."""
    from dcarc_gen.design import design
    from dcarc_gen.spec import load_spec

    d = design(load_spec(EXPENSIVE))
    f = {k.suffix: k.function for k in kernel_sources(d, False)}["control"]
    g = prepare(f)
    prog = IntervalProgram.of_function(g, "u")
    lim = plausibility_limits(d)
    box = {"t_0": (0.0, 10.0)}
    box.update({f"x_{i}": (float(lo), float(hi)) for i, (lo, hi) in
                enumerate(zip(lim.x_lo, lim.x_hi))})
    box.update({f"yd_{i}": (-float(a), float(a)) for i, a in enumerate(lim.yd_abs)})
    box.update({f"theta_hat_{i}": (float(lo), float(hi)) for i, (lo, hi) in
                enumerate(zip(d.theta_min, d.theta_max))})
    lo, hi = prog.evaluate(box)
    rng = np.random.default_rng(3)
    for _ in range(300):
        pt = {k: rng.uniform(a, b) for k, (a, b) in box.items()}
        x = [pt[f"x_{i}"] for i in range(d.nx)]
        yd = [pt[f"yd_{i}"] for i in range(d.nyd)]
        th = [pt[f"theta_hat_{i}"] for i in range(d.n_p)]
        u = float(g(pt["t_0"], x, ca.DM(0, 1) if d.n_c == 0 else [0.0] * d.n_c, th, yd)[0])
        assert lo <= u <= hi
        assert prog.value_at(pt)[0] == pytest.approx(u, rel=1e-12, abs=1e-12)
    syms = [(f"{g.name_in(i)}_{k}", g.sx_in(i)[k]) for i in range(g.n_in())
            for k in range(int(g.nnz_in(i)))]
    same = IntervalProgram(g.call([g.sx_in(i) for i in range(g.n_in())])[0], syms)
    assert same.evaluate(box) == pytest.approx((lo, hi), rel=1e-9)


@pytest.mark.parametrize("spec, precision, proved", [
    (LM, "double", True), (LM, "single", False),        # floats' rounding is not enclosed
    (EXPENSIVE, "double", True),
    (INTEGRAL, "double", False),                          # u reads x_c: any finite value
])
def test_the_check_is_left_out_exactly_where_proved(spec, precision, proved, tmp_path):
    d, folder = generate_into(spec, tmp_path, precision)
    text = (folder / f"dcarc_{d.name}.c").read_text()
    assert ("isfinite(u_new)" not in text) == proved
    readme = " ".join((folder / "README.md").read_text().split())
    assert ("After the law, u needs no finiteness check" in readme) == proved
    assert ("After the law, u is checked for finiteness" in readme) == (not proved)
    if proved:
        assert text.count("u by interval arithmetic over the law") == 2


def test_a_law_that_may_divide_by_zero_keeps_the_check(tmp_path):
    d, folder = generate_into(_pole_spec(tmp_path), tmp_path / "out", "double")
    assert (folder / f"dcarc_{d.name}.c").read_text().count("isfinite(u_new)") == 2
    mod = import_wrapper(folder)
    c = mod.Controller()
    yd0 = np.array(c.reference(0.1), dtype=float)
    c.init(yd0[: d.nx].copy(), yd0)
    yd = np.array([-1.0, 0.0, 0.0])          # plausible (|y_d| <= 2), and x1_d + 1 = 0
    before = _state_bytes(c)
    with pytest.raises(mod.DcarcError) as err:
        c.step(0.1, np.array([0.0, 0.0]), yd)
    assert err.value.code == status.ERR_NUMERIC
    assert _state_bytes(c) == before


def _state_bytes(c):
    return bytes(ctypes.string_at(ctypes.addressof(c.state), ctypes.sizeof(c.state)))


CORNERS = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "dcarc_NAME.h"
static const double XL[] = {XLO}, XH[] = {XHI}, YA[] = {YDA}, TL[] = {TLO}, TH[] = {THI};
static double pick(unsigned bits, int i, double lo, double hi) {
  return ((bits >> i) & 1u) ? hi : lo;
}
int main(void) {
  dcarc_NAME_state s;
  dcarc_real x[DCARC_UNAME_NX], yd[DCARC_UNAME_NYD], u;
  int i, bad = 0, n = 0;
  unsigned c, r;
  const int nx = DCARC_UNAME_NX, nyd = DCARC_UNAME_NYD, np = DCARC_UNAME_NP;
  srand(7);
  for (r = 0; r < 20000u + (1u << (nx + nyd + np)); ++r) {
    c = r;
    for (i = 0; i < nx; ++i) x[i] = 0.5 * (XL[i] + XH[i]);
    for (i = 0; i < nyd; ++i) yd[i] = 0.0;
    if (dcarc_NAME_init(&s, x, yd) != 0) return 2;
    for (i = 0; i < np; ++i) s.theta_hat[i] = r < (1u << (nx + nyd + np))
        ? pick(c, nx + nyd + i, TL[i], TH[i]) : TL[i] + (TH[i] - TL[i]) * rand() / RAND_MAX;
    for (i = 0; i < nx; ++i) x[i] = r < (1u << (nx + nyd + np))
        ? pick(c, i, XL[i], XH[i]) : XL[i] + (XH[i] - XL[i]) * rand() / RAND_MAX;
    for (i = 0; i < nyd; ++i) yd[i] = r < (1u << (nx + nyd + np))
        ? pick(c, nx + i, -YA[i], YA[i]) : YA[i] * (2.0 * rand() / RAND_MAX - 1.0);
    if (dcarc_NAME_step(&s, (r % 3u) ? 0.5 : 1e300, x, yd, &u) != 0 || !isfinite(u)) {
      ++bad;
      if (bad < 5) printf("not OK at %u: u = %g\n", r, (double)u);
    }
    ++n;
  }
  printf("%d of %d\n", bad, n);
  return bad != 0;
}
"""


@pytest.mark.parametrize("spec", [LM, EXPENSIVE], ids=["linear_motor", "expensive"])
def test_proved_controllers_give_a_finite_u_at_the_corners(spec, tmp_path):
    """Every corner of the box the proof covers (x and y_d at their plausibility limits,
    θ̂ at its bounds) and 20000 random points inside: OK and a finite u, t inside the
    window and far outside it (1e300: a flag, not an error)."""
    d, folder = generate_into(spec, tmp_path, "double")
    assert "isfinite(u_new)" not in (folder / f"dcarc_{d.name}.c").read_text()
    lim = plausibility_limits(d)

    def arr(v):
        return ", ".join(repr(float(a)) for a in v)

    src = (CORNERS.replace("UNAME", d.name.upper()).replace("NAME", d.name)
           .replace("{XLO}", "{" + arr(lim.x_lo) + "}").replace("{XHI}", "{" + arr(lim.x_hi) + "}")
           .replace("{YDA}", "{" + arr(lim.yd_abs) + "}")
           .replace("{TLO}", "{" + arr(d.theta_min) + "}")
           .replace("{THI}", "{" + arr(d.theta_max) + "}"))
    main = tmp_path / "corners.c"
    main.write_text(src)
    exe = tmp_path / "corners"
    build.run(["gcc", "-O2", "-std=c99", f"-I{folder}", main, *build.sources(folder), "-lm",
               "-o", exe])
    res = subprocess.run([str(exe)], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout
    assert res.stdout.strip().endswith(f"of {20000 + 2 ** (d.nx + d.nyd + d.n_p)}")


def test_step_k_proof_needs_the_reference_inside_the_checked_box():
    """The reference's enclosure over the window must lie in |y_d| <= yd_abs: true for
    linear_motor's, false once the box is made smaller than the reference's peak."""
    from dcarc_gen.design import design
    from dcarc_gen.spec import load_spec

    d = design(load_spec(LM))
    ref = {k.suffix: k.function for k in kernel_sources(d, False)}["reference"]
    lim = plausibility_limits(d)
    t0, t1 = d.spec.time_window()
    assert checks.reference_within(ref, (t0, t1), lim.yd_abs)
    ts = np.linspace(t0, t1, 2001)
    peak = np.max(np.abs(np.hstack([np.array(ref(t)).ravel()[:, None] for t in ts])), axis=1)
    assert not checks.reference_within(ref, (t0, t1), 0.99 * peak)
