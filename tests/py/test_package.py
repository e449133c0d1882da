"""The Python package against the installed wheel: every documented call, the DataFrames equal
to the files the engine wrote, SALib's own analysis of `to_salib`, errors and interrupts."""
import json
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pyarrow.parquet as pq
import pytest

import auger


def test_a_sweep_runs_and_its_frames_are_the_files(smoke, tmp_path):
    res = smoke.run(out=tmp_path / "smoke", backend="cpu", progress=False)
    assert isinstance(res, auger.Result) and res.kind == "sweep"
    table = pq.read_table(tmp_path / "smoke" / "instances.parquet")
    assert res.instances.equals(table)
    assert res.to_pandas().equals(table.to_pandas())
    import polars as pl

    assert res.to_polars().equals(pl.from_arrow(table))
    assert res.scan().collect().height == table.num_rows == 16
    results = json.loads((tmp_path / "smoke" / "results.json").read_text())
    g = res.groups
    for k, group in enumerate(results["groups"]):
        rows = g[g.group == k]
        assert list(rows["max_radius_mm.mean"]) == group["max_radius_mm"]["mean"]
        assert list(rows["point_m"]) == group["measure_points_m"]
    s = res.spacing_study
    for k, study in enumerate(results["spacing_study"]):
        got = s[s.hardness_f == study["hardness_f"]]
        assert list(got["exceedance_probability"]) == study["exceedance_probability"]
    assert set(res.figures) >= {"exceedance", "radius_depth_group0"}
    assert res.figures["exceedance"]._repr_svg_().lstrip().startswith("<?xml") or "<svg" in res.figures["exceedance"]._repr_svg_()
    assert "<table>" in res._repr_html_() and "sweep" in res._repr_html_()
    assert res.report is not None and res.report.name == "report.html"
    # auger.open of the same folder gives the same values.
    assert auger.open(tmp_path / "smoke").instances.equals(table)


def test_check_validates_without_running(smoke, tmp_path):
    plan = smoke.check()
    assert plan["ok"] and plan["total_instances"] == 16
    assert plan["estimate"]["instances"] == 16
    with pytest.raises(auger.AugerError, match=r"sweep\.instances: line 2, column 13"):
        auger.Sweep.from_str('[sweep]\ninstances = "two"\n').check()
    with pytest.raises(auger.AugerError, match=r"random\.clearance_m"):
        smoke.replace(random={"clearance_m": {"dist": "uniform", "low": 0.06, "high": 0.05}}).check()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        smoke.replace(overrides={"wall_friction": 0.95}).check()
    assert any(issubclass(w.category, auger.AugerWarning) and "wall_friction" in str(w.message) for w in caught)


def test_from_dict_and_replace_round_trip(smoke):
    d = smoke.replace(seed=9).data
    again = auger.Sweep.from_dict(d)
    assert again.data == d and again.data["sweep"]["seed"] == 9
    assert auger.Sweep.from_str(again.to_toml()).data == d


def test_to_salib_reproduces_augers_own_indices(root, tmp_path):
    sweep = auger.Sweep.from_str(
        """
[sweep]
seed = 3
[overrides]
duration_s = 0.6
settle_s = 0.2
perturbation_std = 0.0
[random.clearance_m]
dist = "uniform"
low = 0.045
high = 0.055
[random.wall_friction]
dist = "uniform"
low = 0.2
high = 0.4
[sensitivity]
base_samples = 16
bootstrap = 20
outputs = ["max_radius_any_mm"]
""",
        name="sens",
    )
    res = sweep.run(out=tmp_path / "sens", backend="cpu", progress=False)
    sobol = res.sobol
    si = res.to_salib("max_radius_any_mm", grid_point=0).analyze_sobol(num_resamples=10, seed=1)
    got = si.to_df()
    total, first = got[0], got[1]
    for factor in ["clearance_m", "wall_friction"]:
        row = sobol[(sobol.factor == factor) & (sobol.output == "max_radius_any_mm")].iloc[0]
        assert abs(first.loc[factor, "S1"] - row.S1) < 1e-9
        assert abs(total.loc[factor, "ST"] - row.ST) < 1e-9


def test_simulate_returns_the_time_series_and_summary(tmp_path):
    sim = auger.simulate(duration=0.5, set={"settle_s": 0.1}, backend="cpu", out=tmp_path / "one")
    ts = sim.timeseries
    assert list(ts.columns[:2]) == ["time_s", "p1_x_mm"]
    assert len(ts) > 10 and sim.summary["max_radius_any_mm"] > 0
    assert sim.summary["parameters"]["duration_s"] == 0.5
    with pytest.raises(auger.AugerError, match="hardness_f"):
        auger.simulate(hardness=100, duration=0.5, set={"settle_s": 0.1}, backend="cpu")


def test_open_reads_a_merged_slurm_folder(smoke, tmp_path):
    file = tmp_path / "smoke.toml"
    file.write_text(smoke.to_toml())
    for i in range(2):
        subprocess.run([sys.executable, "-m", "auger", "sweep", str(file), "--backend", "cpu",
                        "--shard", f"{i}/2", "--out", str(tmp_path / f"shard{i}")], check=True,
                       capture_output=True)
    subprocess.run([sys.executable, "-m", "auger", "merge", str(tmp_path / "shard0"), str(tmp_path / "shard1"),
                    "--out", str(tmp_path / "merged")], check=True, capture_output=True)
    merged = auger.open(tmp_path / "merged")
    whole = smoke.run(out=tmp_path / "whole", backend="cpu", progress=False)
    assert merged.instances.equals(whole.instances)
    with pytest.raises(auger.AugerError, match="not a complete auger result"):
        auger.open(tmp_path / "shard0")


def test_an_interrupt_leaves_no_complete_looking_result(root, tmp_path):
    out = tmp_path / "long"
    script = f"""
import auger
s = auger.Sweep.from_toml({str(root / 'sweeps' / 'smoke.toml')!r}).replace(instances=4000)
s.run(out={str(out)!r}, backend="cpu", progress=False)
"""
    child = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True)
    # Once the run owns its folder and has started, interrupt the Python process only: the
    # package forwards SIGINT to the engine and waits for its clean-up.
    deadline = time.time() + 60
    while not (out / "checkpoint").exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    assert child.returncode != 0
    assert "KeyboardInterrupt" in err
    for marker in ["results.json", "report.html", "manifest.json"]:
        assert not (out / marker).exists(), marker
    assert not any(p.name.endswith(".tmp") for p in out.iterdir())


def test_python_dash_m_runs_the_cli():
    o = subprocess.run([sys.executable, "-m", "auger", "--version"], capture_output=True, text=True)
    assert o.returncode == 0 and o.stdout.startswith("auger ")


def test_the_quickstart_notebook_runs(root, tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.read(root / "examples" / "quickstart.ipynb", as_version=4)
    monkeypatch.chdir(root)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(root)}})
    client.execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not any(o.output_type == "error" for o in outputs)
    assert any("text/html" in o.get("data", {}) for o in outputs), "a rich summary was displayed"
