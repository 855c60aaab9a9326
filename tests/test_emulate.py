"""Issue 15: the Cortex-M4F emulation of a generated controller computes the same u as
the x86 build of the same folder (single precision), and its counts are consistent."""

import numpy as np
import pytest
from helpers import ROOT, generate_into, import_wrapper

from dcarc_gen.codegen.emulate import (
    CLASSES,
    Emulator,
    arm_available,
    build_elf,
    estimate_cycles,
    mix_summary,
)

pytestmark = pytest.mark.skipif(not arm_available(), reason="arm-none-eabi-gcc not installed")

SPEC = ROOT / "examples" / "linear_motor.yaml"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("emu")
    _, folder = generate_into(SPEC, out, "single")
    return folder, build_elf(folder, out / "arm")


def _close(a, b):
    assert abs(a - b) <= 1e-6 * max(abs(a), abs(b), 1e-30), (a, b)


def test_emulated_step_k_matches_x86(built):
    folder, elf = built
    emu = Emulator(elf, "single")
    host = import_wrapper(folder).Controller()
    rng = np.random.default_rng(15)
    yd0 = host.reference(0.0)
    x0 = yd0[: len(yd0) - 1]
    host.init(x0, yd0)
    assert emu.init(x0, yd0).rc == 0
    counts = []
    for k in range(1, 41):
        x = host.reference(k * 1e-4)[: len(x0)] + rng.normal(0, 0.01, len(x0))
        r = emu.step_k(k, x)
        assert r.rc == 0
        _close(r.u, host.step_k(k, x))
        counts.append(r.instructions)
        mix = mix_summary(r.mix)
        assert set(mix) <= set(CLASSES) and sum(mix.values()) == r.instructions
        assert mix.get("fpu", 0) > 0  # hard float: the law runs on the FPU
        c = estimate_cycles(r.mix)
        assert r.instructions <= c["cycles_low"] <= c["cycles"] <= c["cycles_high"]
    theta = host.theta_hat
    np.testing.assert_allclose(emu.reals("emu_state", len(theta)), theta, rtol=1e-6)
    assert min(counts) > 50


def test_emulated_step_and_errors_match_x86(built):
    folder, elf = built
    emu = Emulator(elf, "single")
    mod = import_wrapper(folder)
    host = mod.Controller()
    yd0 = host.reference(0.0)
    x0 = yd0[: len(yd0) - 1]
    host.init(x0, yd0)
    emu.init(x0, yd0)
    for i in range(1, 11):
        t = i * 1e-4
        yd = host.reference(t)
        x = yd[: len(x0)] + 0.02
        r = emu.step(t, x, yd)
        assert r.rc == 0
        _close(r.u, host.step(t, x, yd))
    bad = emu.step(2e-3, [float("nan")] * len(x0), yd)
    with pytest.raises(mod.DcarcError) as err:
        host.step(2e-3, [float("nan")] * len(x0), yd)
    assert bad.rc == err.value.code != 0


@pytest.mark.parametrize("target,precision,rel", [("m0plus", "single", 1e-6),
                                                  ("m4f", "double", 1e-12)])
def test_other_targets_match_x86(tmp_path, target, precision, rel):
    """Cortex-M0+ (soft float, ARMv6-M) and double precision on the M4F (software double)
    compute the host's u; the M0+ build has no FPU instruction at all, and both cost far more
    instructions than the single-precision M4F step."""
    _, folder = generate_into(SPEC, tmp_path, precision)
    emu = Emulator(build_elf(folder, tmp_path / "arm", target), precision, target)
    host = import_wrapper(folder).Controller()
    rng = np.random.default_rng(16)
    yd0 = host.reference(0.0)
    x0 = yd0[: len(yd0) - 1]
    host.init(x0, yd0)
    assert emu.init(x0, yd0).rc == 0
    counts = []
    for k in range(1, 21):
        x = host.reference(k * 1e-4)[: len(x0)] + rng.normal(0, 0.01, len(x0))
        r = emu.step_k(k, x)
        assert r.rc == 0
        u = host.step_k(k, x)
        assert abs(r.u - u) <= rel * max(abs(u), 1e-30), (r.u, u)
        counts.append(r.instructions)
        if target == "m0plus":
            assert r.mix.get("fpu", 0) == 0
    assert min(counts) > 1500  # the single-precision M4F step is ~700 instructions
