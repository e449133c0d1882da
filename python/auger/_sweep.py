"""A sweep file as a Python value: built from TOML text, a file or a dict, changed with
`replace`, validated by the engine (`check`) and run (`run`)."""
import copy
import tempfile
import tomllib
from pathlib import Path

import tomli_w

from . import _run
from ._result import Result


class Sweep:
    """One sweep file's contents (the [sweep], [overrides], [random.*], [grid], ... tables)."""

    def __init__(self, data, *, name="sweep", path=None, text=None):
        self.data = copy.deepcopy(data)
        self.name = name
        # The file it came from, while unchanged: the engine then reads (and reports) it.
        self._path = path
        self._text = text

    @classmethod
    def from_toml(cls, path):
        path = Path(path)
        text = path.read_text()
        return cls(_parse(text, str(path)), name=path.stem, path=path, text=text)

    @classmethod
    def from_str(cls, text, name="sweep"):
        return cls(_parse(text, name), name=name, text=text)

    @classmethod
    def from_dict(cls, data, name="sweep"):
        return cls(data, name=name)

    def to_toml(self):
        """The sweep as TOML text (the file itself while unchanged)."""
        return self._text if self._text is not None else tomli_w.dumps(self.data)

    def replace(self, *, instances=None, seed=None, overrides=None, random=None, grid=None, **sections):
        """A copy with `[sweep] instances`/`seed` set, `overrides`/`random`/`grid` entries merged
        in (a value of None removes the key), and any other section replaced whole."""
        data = copy.deepcopy(self.data)
        sweep = data.setdefault("sweep", {})
        if instances is not None:
            sweep["instances"] = instances
        if seed is not None:
            sweep["seed"] = seed
        for section, changes in (("overrides", overrides), ("random", random), ("grid", grid)):
            if changes:
                table = data.setdefault(section, {})
                for k, v in changes.items():
                    if v is None:
                        table.pop(k, None)
                    else:
                        table[k] = v
        for section, value in sections.items():
            if value is None:
                data.pop(section, None)
            else:
                data[section] = value
        return Sweep(data, name=self.name)

    def _file(self, folder):
        if self._path is not None:
            return str(self._path)
        path = Path(folder) / f"{self.name}.toml"
        path.write_text(self.to_toml())
        return str(path)

    def check(self):
        """The engine's validation without running: the plan, every instance checked, and the
        estimate (`auger sweep FILE --check --json`) as a dict; AugerError names what is wrong."""
        import json
        import warnings

        with tempfile.TemporaryDirectory() as tmp:
            out = _run.run(["sweep", self._file(tmp), "--check", "--json"], progress=False)
        plan = json.loads(out)
        for w in plan.get("warnings", []):
            warnings.warn(w, _run.AugerWarning, stacklevel=2)
        return plan

    def run(self, out, *, backend="auto", threads=0, resume=False, csv=False, progress=True, shard=None):
        """Runs the sweep into the folder `out` (owned by the run, as `auger sweep --out`) and
        returns its Result; progress as a tqdm bar where tqdm is installed."""
        out = Path(out)
        with tempfile.TemporaryDirectory() as tmp:
            args = ["sweep", self._file(tmp), "--out", str(out), "--backend", backend,
                    "--threads", str(threads), "--progress", "json"]
            if resume:
                args.append("--resume")
            if csv:
                args.append("--csv")
            if shard is not None:
                args += ["--shard", shard]
            _run.run(args, progress=progress)
        return Result(out)

    def __repr__(self):
        return f"Sweep({self.name!r}, sections={sorted(self.data)})"


def _parse(text, origin):
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise _run.AugerError(f"{origin}: {e}") from None


def simulate(*, preset="paper", hardness=None, spacing=None, duration=None, dt=None, seed=None,
             set=None, backend="auto", sample_interval=None, out=None):
    """One rod (`auger simulate`): its time series as a pandas DataFrame and its summary."""
    import json

    import pyarrow.csv as pcsv

    def run_in(folder):
        args = ["simulate", "--preset", preset, "--backend", backend, "--out", str(folder)]
        for flag, value in (("--hardness", hardness), ("--spacing", spacing), ("--duration", duration),
                            ("--dt", dt), ("--seed", seed), ("--sample-interval", sample_interval)):
            if value is not None:
                args += [flag, "none" if value == "none" else str(value)]
        for k, v in (set or {}).items():
            args += ["--set", f"{k}={v}"]
        _run.run(args, progress=False)
        folder = Path(folder)
        summary = json.loads((folder / "summary.json").read_text())
        series = pcsv.read_csv(folder / "timeseries.csv")
        return Simulation(series, summary)

    if out is not None:
        return run_in(out)
    with tempfile.TemporaryDirectory() as tmp:
        return run_in(tmp)


class Simulation:
    """One rod's run: `timeseries` (DataFrame, one row per sample) and `summary` (dict)."""

    def __init__(self, table, summary):
        self.table = table
        self.summary = summary

    @property
    def timeseries(self):
        return self.table.to_pandas()

    def __repr__(self):
        return f"Simulation({self.table.num_rows} samples, max radius anywhere {self.summary.get('max_radius_any_mm')} mm)"


