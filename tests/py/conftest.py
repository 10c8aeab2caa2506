"""Shared fixtures: where the built programs are (ctest passes them in the environment)."""
import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def aa_sim() -> str:
    path = os.environ.get("AA_SIM")
    assert path and os.path.exists(path), "AA_SIM must name the aa-sim binary (ctest sets it)"
    return path


def run_sim(aa_sim: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([aa_sim, *args], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    """aa-sim --realtime on a private LCM URL with aa-gateway beside it (one per test module)."""
    from gateway_rig import Rig
    r = Rig(tmp_path_factory.mktemp("rig"))
    yield r
    r.close()
