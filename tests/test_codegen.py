"""Acceptance of the C code generation (issue: embedded C and the Python wrapper)."""

from __future__ import annotations

import ctypes
import re
import shutil
import subprocess

import numpy as np
import pytest
from helpers import ROOT, design_for, generate_into, import_wrapper, table_end_for
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dcarc_gen import __version__
from dcarc_gen.codegen import CodegenError, build
from dcarc_gen.codegen.folder import MANIFEST

EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
IDS = [p.stem for p in EXAMPLES]


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """Every example generated in double and single precision (with a short table)."""
    out = {}
    base = tmp_path_factory.mktemp("gen")
    for p in EXAMPLES:
        for prec in ("double", "single"):
            table = table_end_for(design_for(str(p)), 0.05)
            d, folder = generate_into(p, base / prec, prec, table_end=table)
            out[(p.stem, prec)] = (d, folder)
    return out


def _wrapper(generated, stem, prec):
    d, folder = generated[(stem, prec)]
    return d, folder, import_wrapper(folder)


@pytest.mark.parametrize("cc", ["gcc", "clang"])
@pytest.mark.parametrize("prec", ["double", "single"])
@pytest.mark.parametrize("stem", IDS)
def test_compiles_strict(generated, tmp_path, stem, prec, cc):
    if shutil.which(cc) is None:
        pytest.fail(f"{cc} is not installed (.ci/run installs it)")
    _, folder = generated[(stem, prec)]
    build.compile_objects(folder, tmp_path, cc=cc)
    extra = ["-Wdouble-promotion", "-Wconversion", "-Wshadow"] if prec == "single" else []
    build.compile_objects(folder, tmp_path / "w", cc=cc,
                          flags=build.STRICT_FLAGS + tuple(extra))


@pytest.mark.parametrize("prec,rtol", [("double", 1e-12), ("single", 1e-4)])
@pytest.mark.parametrize("stem", IDS)
def test_agrees_with_python_design(generated, stem, prec, rtol):
    d, folder, mod = _wrapper(generated, stem, prec)
    c = mod.Controller()
    rng = np.random.default_rng(3)
    nc = d.n_c
    lo, hi = d.theta_min, d.theta_max
    dom = np.array([d.spec.domain[s] for s in c.STATES])
    worst = {"u": 0.0, "theta": 0.0, "xc": 0.0}
    dtype = np.float64 if prec == "double" else np.float32
    c.init(0.5 * (dom[:, 0] + dom[:, 1]), c.reference(0.0))  # step refuses a state before init
    for _ in range(1000):
        t = rng.uniform(0, 10)
        x = rng.uniform(dom[:, 0], dom[:, 1])
        yd = np.concatenate([rng.uniform(dom[:d.n, 0], dom[:d.n, 1]) * 0.5,
                             rng.uniform(-2, 2, d.nyd - d.n)])
        th = rng.uniform(lo, hi)
        xc = rng.uniform(-0.01, 0.01, nc)
        # evaluate Python on exactly the values the C side sees
        t, x, yd, th, xc = (np.asarray(v, dtype=dtype).astype(float) for v in (t, x, yd, th, xc))
        c.theta_hat = th
        c.xc = xc
        u = c.step(float(t), x, yd)
        ref = d.control(float(t), x, xc, th, yd)
        scale_u = max(1.0, abs(ref["u"].item()))
        worst["u"] = max(worst["u"], abs(u - ref["u"].item()) / scale_u)
        worst["theta"] = max(worst["theta"], np.max(np.abs(c.theta_hat - ref["theta_next"]) /
                                                    np.maximum(1.0, np.abs(ref["theta_next"]))))
        if nc:
            worst["xc"] = max(worst["xc"], np.max(np.abs(c.xc - ref["xc_next"]) /
                                                  np.maximum(1.0, np.abs(ref["xc_next"]))))
    assert max(worst.values()) < rtol, worst


@pytest.mark.parametrize("stem", IDS)
def test_init_and_reference(generated, stem):
    d, folder, mod = _wrapper(generated, stem, "double")
    c = mod.Controller()
    for t in (0.0, 0.37, 4.2):
        want = np.array(d.functions["reference"](t)).ravel()
        assert np.allclose(c.reference(t), want, rtol=1e-13, atol=1e-14)
    x0 = np.array([0.05 * (i + 1) for i in range(d.nx)])
    c.init(x0, c.reference(0.0))
    assert np.array_equal(c.theta_hat, d.theta0)
    assert np.allclose(c.xc, d.xc0(x0, c.reference(0.0)), rtol=1e-14, atol=1e-15)
    assert c.steps == 0


def _state_bytes(c):
    return bytes(ctypes.string_at(ctypes.addressof(c.state), ctypes.sizeof(c.state)))


@pytest.mark.parametrize("prec", ["double", "single"])
@pytest.mark.parametrize("stem", IDS)
def test_nonfinite_inputs_leave_state_unchanged(generated, stem, prec):
    d, folder, mod = _wrapper(generated, stem, prec)
    c = mod.Controller()
    x0 = np.zeros(d.nx)
    c.init(x0, c.reference(0.0))
    c.step(0.0, x0 + 0.01, c.reference(0.0))
    before = _state_bytes(c)
    yd = c.reference(0.1)
    x = x0 + 0.01
    for bad in (np.nan, np.inf, -np.inf):
        cases = [("t", None)] + [("x", i) for i in range(d.nx)] + \
            [("yd", i) for i in range(d.nyd)]
        for what, i in cases:
            t, xx, yy = 0.1, x.copy(), yd.copy()
            if what == "t":
                t = bad
            elif what == "x":
                xx[i] = bad
            else:
                yy[i] = bad
            with pytest.raises(mod.DcarcError) as err:
                c.step(t, xx, yy)
            assert err.value.code == 2
            assert c._u.value == 0.0  # the documented safe value
            assert _state_bytes(c) == before
        if mod.TABLE_ROWS:
            with pytest.raises(mod.DcarcError) as err:
                xx = x.copy()
                xx[0] = bad
                c.step_k(1, xx)
            assert err.value.code == 2 and _state_bytes(c) == before
    with pytest.raises(mod.DcarcError) as err:
        c.init(np.full(d.nx, np.nan), yd)
    assert err.value.code == 2 and _state_bytes(c) == before
    for k in (mod.TABLE_ROWS,) if mod.TABLE_ROWS else ():
        with pytest.raises(mod.DcarcError) as err:
            c.step_k(k, x)
        assert err.value.code == 4 and _state_bytes(c) == before
    with pytest.raises(ValueError):  # a uint64_t in C: refused by the driver
        c.step_k(-1, x)
    assert _state_bytes(c) == before


@pytest.mark.parametrize("stem", IDS)
def test_two_instances_do_not_interfere(generated, stem):
    d, folder, mod = _wrapper(generated, stem, "double")
    rng = np.random.default_rng(5)
    seq_a = [(k * d.sample_time, rng.uniform(-0.1, 0.1, d.nx)) for k in range(200)]
    seq_b = [(k * d.sample_time, rng.uniform(-0.1, 0.1, d.nx)) for k in range(200)]

    def run_alone(seq):
        c = mod.Controller()
        c.init(seq[0][1], c.reference(0.0))
        return [c.step(t, x, c.reference(t)) for t, x in seq], c.theta_hat, c.xc

    alone_a, alone_b = run_alone(seq_a), run_alone(seq_b)
    a, b = mod.Controller(), mod.Controller()
    a.init(seq_a[0][1], a.reference(0.0))
    b.init(seq_b[0][1], b.reference(0.0))
    ua, ub = [], []
    for (ta, xa), (tb, xb) in zip(seq_a, seq_b):
        ua.append(a.step(ta, xa, a.reference(ta)))
        ub.append(b.step(tb, xb, b.reference(tb)))
    assert ua == alone_a[0] and ub == alone_b[0]
    assert np.array_equal(a.theta_hat, alone_a[1]) and np.array_equal(b.theta_hat, alone_b[1])
    assert np.array_equal(a.xc, alone_a[2]) and np.array_equal(b.xc, alone_b[2])


@pytest.mark.parametrize("stem", IDS)
def test_step_k_matches_online_reference(generated, stem):
    d, folder, mod = _wrapper(generated, stem, "double")
    if not mod.TABLE_ROWS:
        pytest.skip("no table with input dynamics or an envelope (CodegenError tested "
                    "separately)")
    on, tab = mod.Controller(), mod.Controller()
    x0 = np.full(d.n, 0.01)
    for c in (on, tab):
        c.init(x0, c.reference(0.0))
    rng = np.random.default_rng(6)
    for k in range(mod.TABLE_ROWS):
        t = k * d.sample_time
        x = rng.uniform(-0.1, 0.1, d.n)
        u_on = on.step(t, x, on.reference(t))
        u_tab = tab.step_k(k, x)
        assert abs(u_on - u_tab) <= 1e-12 * max(1.0, abs(u_on))
    assert np.allclose(on.theta_hat, tab.theta_hat, rtol=1e-12, atol=1e-15)


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_projection_keeps_theta_in_box(generated, data):
    stem = data.draw(st.sampled_from(IDS))
    d, folder, mod = _wrapper(generated, stem, "double")
    c = mod.Controller()
    c.init(np.zeros(d.nx), c.reference(0.0))
    big = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)
    steps = data.draw(st.integers(min_value=1, max_value=30))
    T, G = d.sample_time, d.adaptation.gamma
    for _ in range(steps):
        t = data.draw(st.floats(0, 10))
        x = np.array(data.draw(st.lists(big, min_size=d.nx, max_size=d.nx)))
        yd = np.array(data.draw(st.lists(big, min_size=d.nyd, max_size=d.nyd)))
        th, xc = c.theta_hat, c.xc
        try:
            c.step(t, x, yd)
        except mod.DcarcError as err:
            assert err.code in (3, 5)  # overflow or implausible input: state untouched
            assert np.array_equal(c.theta_hat, th)
            continue
        assert np.all(np.isfinite(c.theta_hat))
        tau = d.control(t, x, xc, th, yd)["tau"]
        want = np.clip(th + T * G * tau, d.theta_min, d.theta_max)
        assert np.all(c.theta_hat >= d.theta_min) and np.all(c.theta_hat <= d.theta_max)
        assert np.allclose(c.theta_hat, want, rtol=1e-12, atol=1e-12)


def test_no_heap_and_prefixed_symbols(generated, tmp_path):
    for stem in IDS:
        for prec in ("double", "single"):
            _, folder = generated[(stem, prec)]
            objs = build.compile_objects(folder, tmp_path / stem / prec)
            undefined = build.undefined_symbols(objs)
            for bad in ("malloc", "calloc", "realloc", "free"):
                assert bad not in undefined, (stem, prec, undefined)
            exported = build.exported_symbols(objs)
            assert exported, "nothing exported?"
            assert all(s.startswith(f"dcarc_{stem}_") for s in exported), exported


def test_two_controllers_link_into_one_binary(generated, tmp_path):
    (s1, s2) = IDS[:2]
    d1, f1 = generated[(s1, "double")]
    d2, f2 = generated[(s2, "double")]
    main_c = tmp_path / "main.c"
    main_c.write_text(f"""
#include <stdio.h>
#include "dcarc_{s1}.h"
#include "dcarc_{s2}.h"
int main(void) {{
    dcarc_{s1}_state a; dcarc_{s2}_state b;
    dcarc_real xa[DCARC_{s1.upper()}_NX] = {{0}}, xb[DCARC_{s2.upper()}_NX] = {{0}};
    dcarc_real ya[DCARC_{s1.upper()}_NYD], yb[DCARC_{s2.upper()}_NYD];
    dcarc_real ua = 0, ub = 0;
    int k, rc = 0;
    dcarc_{s1}_reference(0.0, ya); dcarc_{s2}_reference(0.0, yb);
    rc |= dcarc_{s1}_init(&a, xa, ya); rc |= dcarc_{s2}_init(&b, xb, yb);
    for (k = 0; k < 10; ++k) {{
        xa[0] = 0.01 * k; xb[0] = -0.01 * k;
        dcarc_{s1}_reference(k * DCARC_{s1.upper()}_SAMPLE_TIME, ya);
        dcarc_{s2}_reference(k * DCARC_{s2.upper()}_SAMPLE_TIME, yb);
        rc |= dcarc_{s1}_step(&a, k * DCARC_{s1.upper()}_SAMPLE_TIME, xa, ya, &ua);
        rc |= dcarc_{s2}_step(&b, k * DCARC_{s2.upper()}_SAMPLE_TIME, xb, yb, &ub);
    }}
    printf("%d %.17g %.17g\\n", rc, ua, ub);
    return rc;
}}
""")
    exe = tmp_path / "both"
    build.run(["cc", *build.STRICT_FLAGS, "-O2", f"-I{f1}", f"-I{f2}", main_c,
               *build.sources(f1), *build.sources(f2), "-lm", "-o", exe])
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    assert out[0] == "0"

    def expect(stem, sign):
        _, folder, mod = _wrapper(generated, stem, "double")
        c = mod.Controller()
        c.init(np.zeros(c.NX), c.reference(0.0))
        u = None
        for k in range(10):
            x = np.zeros(c.NX)
            x[0] = sign * 0.01 * k
            t = k * c.SAMPLE_TIME
            u = c.step(t, x, c.reference(t))
        return u

    assert float(out[1]) == pytest.approx(expect(s1, 1), rel=1e-14)
    assert float(out[2]) == pytest.approx(expect(s2, -1), rel=1e-14)


def test_folder_carries_spec_and_hash(tmp_path):
    import hashlib

    for stem in IDS:
        _, folder = generate_into(ROOT / "examples" / f"{stem}.yaml", tmp_path / stem,
                                  rate_check=True)   # the example exactly as shipped
        spec = (folder / "spec.yaml").read_bytes()
        assert spec == (ROOT / "examples" / f"{stem}.yaml").read_bytes()
        sha = hashlib.sha256(spec).hexdigest()
        assert (folder / "spec.sha256").read_text().split()[0] == sha
        header = (folder / f"dcarc_{stem}.h").read_text().replace("\\\n", "")
        assert re.search(rf'#define DCARC_{stem.upper()}_SPEC_SHA256\s+"{sha}"', header)
        assert f'"dcarc-gen {__version__}"' in header
        for f in folder.iterdir():
            if f.name.startswith("spec.") or f.name == MANIFEST or f.suffix in (".so", ".o") \
                    or f.name.endswith(".so.build") or f.is_dir():
                continue  # the spec copy, the manifest, and what the wrapper built
            head = " ".join(f.read_text().splitlines()[:2])  # the banner: two lines at most
            assert "do not edit" in head and sha in head and f"dcarc-gen {__version__}" in head


def test_generated_kernel_matches_casadi_codegen(generated, tmp_path):
    """Oracle: CasADi's own C code generator on the same Function gives the same numbers."""
    import casadi as ca

    stem = "third_order_integral"
    d, folder = generated[(stem, "double")]
    assert d.backstepping is None
    f = d.functions["control"]
    sym = [f.sx_in(i) for i in range(f.n_in())]
    outs = dict(zip(f.name_out(), f.call(sym)))
    g = ca.Function("oracle_ctrl", sym, [outs["u"]])
    cg = ca.CodeGenerator("oracle.c", {"with_header": False})
    cg.add(g)
    cg.generate(str(tmp_path) + "/")
    lib = build.run(["cc", "-O2", "-fPIC", "-shared", tmp_path / "oracle.c", "-o",
                     tmp_path / "oracle.so", "-lm"])
    del lib
    imported = ca.external("oracle_ctrl", str(tmp_path / "oracle.so"))
    mod = import_wrapper(folder)
    c = mod.Controller()
    c.init(np.zeros(d.n), c.reference(0.0))
    rng = np.random.default_rng(9)
    for _ in range(200):
        t, x = rng.uniform(0, 10), rng.uniform(-0.5, 0.5, d.n)
        yd, th, xc = rng.uniform(-0.5, 0.5, d.n + 1), rng.uniform(d.theta_min, d.theta_max), \
            rng.uniform(-0.01, 0.01, d.n_c)
        c.theta_hat, c.xc = th, xc
        u = c.step(t, x, yd)
        want = float(imported(t, x, xc, th, yd))
        assert u == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_atomic_write_leaves_nothing_on_error(tmp_path, monkeypatch):
    from dcarc_gen.codegen import folder as codegen

    spec = EXAMPLES[0]
    out = tmp_path / "out"
    with pytest.raises(CodegenError):
        generate_into(spec, out, table_end=1e9)
    assert not out.exists() or list(out.iterdir()) == []
    # a failure half-way through writing
    calls = {"n": 0}
    real_write = codegen._write

    def flaky(path, data):
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError("disk full")
        return real_write(path, data)

    monkeypatch.setattr(codegen, "_write", flaky)
    with pytest.raises(OSError):
        generate_into(spec, out)
    monkeypatch.undo()
    assert not out.exists() or list(out.iterdir()) == []
    # an earlier good folder survives a failed regeneration untouched
    _, folder = generate_into(spec, out)
    before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    calls["n"] = 0
    monkeypatch.setattr(codegen, "_write", flaky)
    with pytest.raises(OSError):
        generate_into(spec, out)
    monkeypatch.undo()
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} == before
    assert [p.name for p in out.iterdir()] == [folder.name]


def test_refuses_to_overwrite_a_foreign_folder(tmp_path):
    spec = EXAMPLES[0]
    d = design_for(str(spec))
    (tmp_path / d.name).mkdir()
    (tmp_path / d.name / "notes.txt").write_text("mine")
    with pytest.raises(CodegenError):
        generate_into(spec, tmp_path)
    assert (tmp_path / d.name / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize("tool", ["make", "cmake"])
def test_generated_build_files_build_both_libraries(generated, tmp_path, tool):
    if shutil.which(tool) is None:
        pytest.fail(f"{tool} is not installed (.ci/run installs it)")
    stem = IDS[0]
    _, folder = generated[(stem, "double")]
    work = tmp_path / stem
    shutil.copytree(folder, work, ignore=shutil.ignore_patterns("*.so", "*.o"))
    if tool == "make":
        subprocess.run(["make", "-s", "CFLAGS=-O2 -Werror"], cwd=work, check=True,
                       capture_output=True)
        out = work
    else:
        subprocess.run(["cmake", "-S", ".", "-B", "build", "-DCMAKE_C_FLAGS=-Werror"],
                       cwd=work, check=True, capture_output=True)
        subprocess.run(["cmake", "--build", "build"], cwd=work, check=True, capture_output=True)
        out = work / "build"
    assert (out / f"libdcarc_{stem}.a").is_file()
    assert (out / f"libdcarc_{stem}.so").is_file()


def test_table_with_input_dynamics_is_refused(tmp_path):
    spec = ROOT / "examples" / "linear_motor_force.yaml"
    with pytest.raises(CodegenError) as err:
        generate_into(spec, tmp_path, table_end=0.1)
    assert "input dynamics" in str(err.value)
    assert not (tmp_path / "linear_motor_force").exists()
