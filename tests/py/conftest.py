import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture
def root():
    return ROOT


@pytest.fixture
def smoke(root):
    import auger

    # A small smoke sweep: 4 grid points × 4 rods of 0.6 s.
    return auger.Sweep.from_toml(root / "sweeps" / "smoke.toml").replace(
        instances=4, overrides={"duration_s": 0.6, "settle_s": 0.2}
    )


os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")
