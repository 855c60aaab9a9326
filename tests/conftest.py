"""Shared fixtures: the bundled examples, designed once per test session.

Plain helpers (spec builders, ``design_of``) live in ``tests/helpers.py``.
"""

from __future__ import annotations

import pytest
from helpers import EXAMPLES, IDS, design_for


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true", default=False,
                     help="rewrite generated/ from the examples instead of comparing")


@pytest.fixture(params=EXAMPLES, ids=IDS)
def example_path(request):
    """Each bundled example spec in turn."""
    return request.param


@pytest.fixture
def example_design(example_path):
    """The design of each bundled example (computed once per session)."""
    return design_for(str(example_path))


@pytest.fixture(scope="session")
def sim_cache(tmp_path_factory):
    """One folder for the compiled closed-loop simulators of the whole session."""
    return tmp_path_factory.mktemp("simcache")


@pytest.fixture
def shared_sim_cache(sim_cache, monkeypatch):
    """Point the simulator cache at the session folder (builds are reused across tests)."""
    monkeypatch.setenv("DCARC_GEN_CACHE", str(sim_cache))
    return sim_cache
