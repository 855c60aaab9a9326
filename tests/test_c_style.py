"""The emitted C reads like a code generator's: signature comments with array sizes,
sections in each kernel, dcarc_real in the prototypes, ASCII, short lines, array
lengths in the header's docs, kernel symbols internal and collision-free."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest
from helpers import (
    ROOT,
    api_functions,
    base_spec,
    design_for,
    design_of,
    generate_into,
    import_wrapper,
    table_end_for,
)

from dcarc_gen.codegen import CConfig, build, render
from dcarc_gen.verify import simulate

EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
IDS = [p.stem for p in EXAMPLES]
LONG_NAME = "a_controller_whose_name_is_forty_chars_x"
MAX_COLUMNS = 99


def _table(d):
    return table_end_for(d, 0.003)


@pytest.fixture(scope="module")
def folders():
    """name -> (design, {file: text}) for every example in both precisions (with a table
    where allowed), a controller with a 40-character name, and the simulator sources."""
    out = {}
    for p in EXAMPLES:
        d = design_for(str(p))
        for prec in ("double", "single"):
            files = render(d, p.read_bytes(), CConfig(prec, _table(d)))
            out[f"{p.stem}/{prec}"] = (d, {k: v.decode("utf-8") for k, v in files.items()})
        sim = simulate.simulator_sources(d, (None, None) if d.backstepping else None)
        out[f"{p.stem}/sim"] = (d, {k: v.decode("utf-8") for k, v in sim.items()})
    data = base_spec(3, "integral")
    data["name"] = LONG_NAME
    d = design_of(data)
    assert len(d.name) == 40  # the longest name the spec accepts
    out["long/double"] = (d, {k: v.decode() for k, v in
                              render(d, b"spec", CConfig("double", 0.001)).items()})
    out["long/sim"] = (d, {k: v.decode() for k, v in simulate.simulator_sources(d).items()})
    return out


def _c_files(files):
    return {k: v for k, v in files.items() if k.endswith((".c", ".h"))}


def _code(text):
    """C text without its comments."""
    return re.sub(r"/\*.*?\*/", " ", text, flags=re.DOTALL)


def test_every_emitted_c_line_is_ascii_and_short(folders):
    for key, (_, files) in folders.items():
        for name, text in _c_files(files).items():
            for no, line in enumerate(text.splitlines(), 1):
                assert line.isascii(), f"{key}/{name}:{no}: {line}"
                assert len(line) <= MAX_COLUMNS, f"{key}/{name}:{no} ({len(line)}): {line}"


def _kernel_defs(text):
    """(signature comment, C name, body) of each function defined in a kernel file."""
    pat = re.compile(r"/\* (\w+: \(.*?\) -> \(.*?\)) \*/\n(?:\w+__INLINE\n)?void (\w+)\((.*?)\)\n"
                     r"\{\n(.*?)\n\}\n", re.DOTALL)
    return [(" ".join(m.group(1).replace("\n *", " ").split()), m.group(2), m.group(3),
             m.group(4)) for m in pat.finditer(text)]




@pytest.mark.parametrize("stem", IDS)
def test_kernel_signature_comments_and_sections(folders, stem):
    d, files = folders[f"{stem}/double"]
    kernel = files[f"dcarc_{stem}__kernel.h"]
    assert f"dcarc_{stem}__kernel.c" not in files  # the law is defined in the header
    defs = {name: (comment, args, body) for comment, name, args, body in _kernel_defs(kernel)}
    nx, nc, np_, nyd = d.nx, d.n_c, d.n_p, d.nyd
    want = {"control": f"control: (t, x[{nx}], xc[{nc}], theta_hat[{np_}], "
                       f"yd[{nyd}]) -> (u, theta_next[{np_}], xc_next[{nc}])",
            "xc0": f"xc0: (x0[{nx}], yd0[{nyd}]) -> (xc0[{nc}])"}
    if d.model.envelope is None:  # over an envelope the caller brings yd
        want["reference"] = f"reference: (t) -> (yd[{nyd}])"
    if table_end_for(d, 1.0) is not None:
        want["control_tab"] = (f"control_tab: (t, x[{nx}], xc[{nc}], "
                               f"theta_hat[{np_}], yd[{nyd}], phi_d[{np_}]) -> "
                               f"(u, theta_next[{np_}], xc_next[{nc}])")
    f = d.functions["control"]
    diag = [(n, f.size1_out(i)) for i, n in enumerate(f.name_out())
            if n not in ("u", "theta_next", "xc_next") and f.size1_out(i) > 0]
    want["control_diag"] = (f"control_diag: (t, x[{nx}], xc[{nc}], theta_hat[{np_}], "
                            f"yd[{nyd}]) -> (u, theta_next[{np_}], xc_next[{nc}], "
                            + ", ".join(n if k == 1 else f"{n}[{k}]" for n, k in diag) + ")")
    assert sorted(defs) == sorted(f"dcarc_{stem}__k_{k}" for k in want)
    for suffix, comment in want.items():
        got, args, body = defs[f"dcarc_{stem}__k_{suffix}"]
        assert got == comment
        assert "double" not in args and "float" not in args and "dcarc_real" in args
        lines = [ln.strip() for ln in body.splitlines()]
        heads = [i for i, ln in enumerate(lines) if ln.startswith("/* ")]
        titles = [lines[i] for i in heads]
        assert titles[0] == "/* inputs */" and titles[2] == "/* outputs */", titles
        n_terms = int(re.fullmatch(r"/\* intermediate terms \((\d+)\) \*/", titles[1]).group(1))
        terms = lines[heads[1] + 1: heads[2]]
        assert len(terms) == n_terms and all(re.fullmatch(r"w\d+ = .+;", t) for t in terms)
        # every output element is written once, in order, in the outputs section
        outs = lines[heads[2] + 1:]
        for out_name, size in re.findall(r"(\w+)\[(\d+)\]", comment.split("->")[1]):
            written = [o.split(" = ")[0] for o in outs if o.startswith(f"{out_name}[")]
            assert written == [f"{out_name}[{e}]" for e in range(int(size))]
            assert int(size) or f"(void){out_name};" in outs
        assert suffix != "control" or outs[0].startswith("u[0] = ")


@pytest.mark.parametrize("prec", ["double", "single"])
def test_prototypes_and_kernels_spell_dcarc_real(folders, prec):
    for stem in IDS:
        _, files = folders[f"{stem}/{prec}"]
        for name, text in _c_files(files).items():
            code = _code(text)
            code = code.replace(f"typedef {'double' if prec == 'double' else 'float'} "
                                "dcarc_real;", "")
            assert not re.search(r"\b(double|float)\b", code), (stem, name)
        decls = re.findall(r"void (dcarc_\w+__k_\w+)\(([^)]*)\)\n\{",
                           files[f"dcarc_{stem}__kernel.h"])
        assert len(decls) >= 3
        assert all("dcarc_real" in args for _, args in decls)


ARRAY_LENGTH = {"x0": "NX", "yd0": "NYD", "x": "NX", "yd": "NYD"}


@pytest.mark.parametrize("stem", IDS)
def test_header_docs_give_every_array_length(folders, stem):
    d, files = folders[f"{stem}/double"]
    header = files[f"dcarc_{stem}.h"]
    protos = re.findall(r"(/\*(?:(?!\*/).)*\*/)\n((?:int|void|size_t) dcarc_\w+\([^;]*\));",
                        header, re.DOTALL)
    names = {re.match(r"\w+ (dcarc_\w+)\(", p).group(1) for _, p in protos}
    assert names == {f"dcarc_{stem}_{f}" for f in api_functions(d)}
    n_arrays = 0
    for doc, proto in protos:
        for arr in re.findall(r"(\w+)\[\]", proto):
            n_arrays += 1
            assert f"{arr}[{ARRAY_LENGTH[arr]}]" in doc, (proto, doc)
    assert n_arrays == 6  # x0, yd0; x, yd; x; yd
    for sym in ("NX", "NYD", "NP"):
        assert re.search(rf"#define DCARC_{stem.upper()}_{sym} \d+", header)


@pytest.mark.parametrize("stem", IDS)
def test_readme_lists_one_plausibility_interval_per_state(folders, stem):
    d, files = folders[f"{stem}/double"]
    readme = files["README.md"]
    names = list(d.spec.plant.states) + ([d.spec.plant.input] if d.backstepping else [])
    m = d.spec.controller.limits.sensor_margin
    for s in names:
        lo, hi = d.spec.domain[s]
        got = re.search(rf"^- {s}: \[(\S+), (\S+)\]$", readme, re.MULTILINE)
        assert got, s
        assert float(got.group(1)) == pytest.approx(lo - m * (hi - lo), rel=1e-5)
        assert float(got.group(2)) == pytest.approx(hi + m * (hi - lo), rel=1e-5)


def _api_of(header):
    return set(re.findall(r"^(?:int|void|size_t) (dcarc_\w+)\(", header, re.MULTILINE))


@pytest.mark.parametrize("stem", IDS)
def test_shared_library_exports_only_the_api(stem, tmp_path):
    spec = ROOT / "examples" / f"{stem}.yaml"
    d = design_for(str(spec))
    for table in {None, _table(d)}:
        _, folder = generate_into(spec, tmp_path / str(table), table_end=table)
        lib = build.compile_shared(folder, tmp_path / f"lib{table}.so")
        api = _api_of((folder / f"dcarc_{stem}.h").read_text())
        documented = {f"dcarc_{stem}_{f}" for f in api_functions(d)}
        assert api == documented
        assert set(build.dynamic_symbols(lib)) == api


def test_a_controller_named_x_kernel_links_beside_x(tmp_path):
    """foo's internal symbols cannot collide with foo_kernel's API (or anyone's)."""
    folders, designs = {}, {}
    for i, name in enumerate(("foo", "foo_kernel")):
        data = base_spec(2, "integral")
        data["name"] = name
        data["reference"] = f"0.{i + 2}*sin(t)"
        d = design_of(data)
        designs[name] = d
        folders[name] = d, (render(d, name.encode(), CConfig("double", 0.01)))
    objs = []
    for name, (_, files) in folders.items():
        folder = tmp_path / name
        folder.mkdir()
        for k, v in files.items():
            (folder / k).write_bytes(v)
        objs += build.compile_objects(folder, tmp_path / "obj" / name)
    defined = {}
    for name in folders:
        for sym in build.exported_symbols(sorted((tmp_path / "obj" / name).glob("*.o"))):
            assert sym not in defined, f"{sym} defined by {defined.get(sym)} and {name}"
            defined[sym] = name
    main_c = tmp_path / "main.c"
    main_c.write_text(r"""
#include <stdio.h>
#include "dcarc_foo.h"
#include "dcarc_foo_kernel.h"
int main(void) {
    dcarc_foo_state a; dcarc_foo_kernel_state b;
    dcarc_real x[2] = {0.01, 0.0}, ya[3], yb[3], ua = 0, ub = 0;
    int k, rc = 0;
    dcarc_foo_reference(0.0, ya); dcarc_foo_kernel_reference(0.0, yb);
    rc |= dcarc_foo_init(&a, x, ya); rc |= dcarc_foo_kernel_init(&b, x, yb);
    for (k = 0; k < 20; ++k) {
        dcarc_real t = k * DCARC_FOO_SAMPLE_TIME;
        dcarc_foo_reference(t, ya); dcarc_foo_kernel_reference(t, yb);
        rc |= dcarc_foo_step(&a, t, x, ya, &ua);
        rc |= dcarc_foo_kernel_step(&b, t, x, yb, &ub);
        rc |= dcarc_foo_step_k(&a, k, x, &ua);
    }
    printf("%d %.17g %.17g %.17g\n", rc, ua, ub, yb[0]);
    return rc;
}
""")
    exe = tmp_path / "both"
    build.run(["cc", *build.STRICT_FLAGS, f"-I{tmp_path / 'foo'}", f"-I{tmp_path / 'foo_kernel'}",
               main_c, *objs, "-lm", "-o", exe])
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    assert out[0] == "0"

    def alone(name, use_table):
        d = designs[name]
        folder = tmp_path / name
        mod = import_wrapper(folder)
        c = mod.Controller()
        x = np.array([0.01, 0.0])
        c.init(x, c.reference(0.0))
        u = None
        for k in range(20):
            t = k * d.sample_time
            u = c.step(t, x, c.reference(t))
            if use_table:
                u = c.step_k(k, x)
        return u

    assert float(out[1]) == alone("foo", True)
    assert float(out[2]) == alone("foo_kernel", False)
    assert float(out[3]) == pytest.approx(0.3 * np.sin(19 * designs["foo"].sample_time),
                                          rel=1e-12)
