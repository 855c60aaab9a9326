"""Bad arguments of the Python API raise an error naming the argument (docs/api.md: the
errors are the command line's), and the command line reuses the same checks."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

import dcarc_gen
from dcarc_gen.api.steps import ArgumentError, ArgumentTypeError
from dcarc_gen.cli import main
from dcarc_gen.errors import DcarcError


@pytest.fixture(scope="module")
def first_order():
    return dcarc_gen.design("first_order")


def _raises(kind, argument, call):
    """``call()`` raises ``kind``, a DcarcError whose message starts with ``argument:``."""
    with pytest.raises(kind) as info:
        call()
    err = info.value
    assert isinstance(err, DcarcError), type(err)
    assert str(err).startswith(f"{argument}: "), str(err)
    return str(err)


@pytest.mark.parametrize("runs", [0, -3, 100001])
def test_simulate_runs_out_of_range(first_order, runs):
    msg = _raises(ValueError, "runs", lambda: dcarc_gen.simulate(first_order, runs=runs))
    assert f"got {runs}" in msg and "[1, 100000]" in msg


def test_simulate_runs_not_an_integer(first_order):
    _raises(TypeError, "runs", lambda: dcarc_gen.simulate(first_order, runs=2.5))
    _raises(TypeError, "runs", lambda: dcarc_gen.simulate(first_order, runs=True))


def test_simulate_duration_of_monte_carlo(first_order):
    _raises(ValueError, "duration",
            lambda: dcarc_gen.simulate(first_order, runs=2, duration=float("nan")))


def test_compare_arguments(first_order):
    msg = _raises(ValueError, "runs", lambda: dcarc_gen.compare(first_order, runs=0))
    assert "[1, 1000]" in msg
    msg = _raises(ValueError, "gammas", lambda: dcarc_gen.compare(first_order, gammas=[]))
    assert "at least one" in msg
    msg = _raises(ValueError, "gammas", lambda: dcarc_gen.compare(first_order, gammas=[1, -1]))
    assert "got -1" in msg
    _raises(TypeError, "gammas", lambda: dcarc_gen.compare(first_order, gammas="1,2"))
    msg = _raises(TypeError, "noise",
                  lambda: dcarc_gen.compare(first_order, noise="x1=0.004"))
    assert "mapping" in msg and "got str" in msg
    _raises(ValueError, "noise", lambda: dcarc_gen.compare(first_order, noise={"x9": 0.1}))
    _raises(ValueError, "duration", lambda: dcarc_gen.compare(first_order, duration=0))
    _raises(TypeError, "spec", lambda: dcarc_gen.compare(3.5))


def test_tune_arguments():
    for name, kw in [("rate", {"rate": -1}), ("rate", {"rate": float("inf")}),
                     ("u_max", {"u_max": 0}), ("accuracy", {"accuracy": float("nan")})]:
        args = {"accuracy": 0.05, **kw}
        msg = _raises(ValueError, name,
                      lambda args=args: dcarc_gen.tune("first_order", maxiter=1, **args))
        assert "finite number > 0" in msg
    _raises(TypeError, "spec", lambda: dcarc_gen.tune(None, 0.05))


def test_generate_into_a_file_is_refused_as_the_cli_refuses_it(first_order, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(DcarcError) as info:
        dcarc_gen.generate(first_order, f)
    assert str(info.value) == f"{f}: it is not a folder (out)"
    with pytest.raises(DcarcError) as info:
        dcarc_gen.generate(first_order, f / "sub")
    assert str(info.value) == f"{f / 'sub'}: {f} is not a folder (out)"
    # the CLI's message is the same check with the option's name
    res = CliRunner().invoke(main, ["generate", "first_order", "-o", str(f)])
    assert res.exit_code == 2 and f"{f}: it is not a folder (-o/--out)" in res.output


@pytest.mark.parametrize("clock", [0, -1.0, float("nan"), float("inf")])
def test_generate_clock_is_checked_without_footprint_too(first_order, clock, tmp_path):
    """The command line refuses such a --clock; the API refuses it whether or not
    footprint would use it, and writes nothing."""
    msg = _raises(ValueError, "clock",
                  lambda: dcarc_gen.generate(first_order, tmp_path, clock=clock))
    assert "finite number > 0" in msg
    assert not list(tmp_path.iterdir())
    _raises(TypeError, "clock", lambda: dcarc_gen.generate(first_order, tmp_path, clock="1e8"))


def test_jobs_and_a_scheduler_are_refused_together(first_order):
    """--jobs was silently ignored beside --scheduler (the cluster's workers run the
    campaign): both the API and the command line refuse the pair, before any work."""
    msg = _raises(ValueError, "jobs", lambda: dcarc_gen.simulate(
        first_order, runs=2, jobs=2, scheduler="tcp://127.0.0.1:1"))
    assert "cluster" in msg
    res = CliRunner().invoke(main, ["simulate", "first_order", "--runs", "2", "--jobs", "2",
                                    "--scheduler", "tcp://127.0.0.1:1"])
    assert res.exit_code == 2 and "--jobs sets the local pool" in res.output


def test_design_rejects_other_types():
    for bad in (123, None, 1.5, [1]):
        msg = _raises(TypeError, "spec", lambda bad=bad: dcarc_gen.design(bad))
        assert "a Spec, a Design, a spec file or the name of a bundled example" in msg
        assert type(bad).__name__ in msg
    _raises(TypeError, "path_or_name", lambda: dcarc_gen.load_spec(123))


def test_steps_take_names_specs_and_designs_alike(tmp_path):
    """Like design() and compare(), generate/simulate/initial_state design a name, path
    or Spec on the fly and reject anything else naming the argument."""
    spec = dcarc_gen.load_spec("first_order")
    d = dcarc_gen.design(spec)
    assert dcarc_gen.design(d).e1_final_bound == d.e1_final_bound
    by_name = dcarc_gen.generate("first_order", tmp_path / "a")
    by_spec = dcarc_gen.generate(spec, tmp_path / "b")
    by_design = dcarc_gen.generate(d, tmp_path / "c")
    names = sorted(p.name for p in by_design.iterdir())
    assert sorted(p.name for p in by_name.iterdir()) == names
    for other in (by_name, by_spec):
        for f in ("dcarc_first_order.c", "dcarc_first_order.h"):
            assert (other / f).read_bytes() == (by_design / f).read_bytes()
    path = dcarc_gen.api.spec_path("first_order")
    sc = {"name": "off", "initial_error": 0.01}
    x0 = dcarc_gen.initial_state(d, sc)
    for given in ("first_order", Path(path), spec):
        assert (dcarc_gen.initial_state(given, sc) == x0).all()
    _raises(TypeError, "design", lambda: dcarc_gen.simulate(42))
    _raises(TypeError, "design", lambda: dcarc_gen.generate(object(), tmp_path / "d"))
    _raises(TypeError, "design", lambda: dcarc_gen.initial_state(None))
    _raises(TypeError, "out", lambda: dcarc_gen.generate(d, None))


def test_plant_iosystem_rejects_other_types():
    pytest.importorskip("control")
    _raises(TypeError, "design", lambda: dcarc_gen.plant_iosystem(None))


def test_cli_options_use_the_api_checks():
    """The CLI's number options are checked by the API's functions; their messages keep
    the option's name (click's) and exit status 2."""
    runner = CliRunner()
    res = runner.invoke(main, ["tune", "first_order", "--accuracy", "0.05", "--rate", "-1"])
    assert res.exit_code == 2
    assert "Invalid value for '--rate': must be a finite number > 0, got -1" in res.output
    res = runner.invoke(main, ["compare", "first_order", "--gammas", "1,-1"])
    assert res.exit_code == 2
    assert "--gammas: each scale must be a finite number in [0, 1e+06], got -1" in res.output
    res = runner.invoke(main, ["compare", "first_order", "--noise", "x9=1"])
    assert res.exit_code == 2 and "--noise: 'x9' is not a measured state" in res.output


def test_argument_errors_are_value_and_type_errors():
    assert issubclass(ArgumentError, ValueError) and issubclass(ArgumentError, DcarcError)
    assert issubclass(ArgumentTypeError, TypeError)
    assert issubclass(ArgumentTypeError, DcarcError)
