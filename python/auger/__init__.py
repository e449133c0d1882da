"""auger: Monte Carlo sweeps of auger drill-rod vibration, from Python.

The engine is the `auger` command line this wheel ships; this package builds its sweep files,
runs it (progress as a tqdm bar, its errors as AugerError, its warnings as AugerWarning) and
reads the folders it writes.

    import auger
    sweep = auger.Sweep.from_toml("sweeps/smoke.toml").replace(instances=16)
    res = sweep.run(out="out/smoke", backend="cpu")
    res.to_pandas()          # one row per rod
"""
from ._result import Figure, Result, open
from ._run import AugerError, AugerWarning
from ._sweep import Simulation, Sweep, simulate

__all__ = ["AugerError", "AugerWarning", "Figure", "Result", "Simulation", "Sweep", "open", "simulate"]
__version__ = "0.1.0"
