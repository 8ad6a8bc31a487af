"""Running studies: local processes vs a Dask LocalCluster bit for bit, kill and resume, failures, the FE cache.

The study is tiny (coarse Morley mesh, one doublet, 120 Floquet steps): a
friction sweep over 2 values x 3 tolerance replicates, seed 0, in which
replicate 0 draws a hole that cuts the hub (a GeometryError) and replicates
1 and 2 are two distinct geometries: 6 samples, 2 failed, 2 FE solves.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from discsqueal.cli import main
from discsqueal.files.study import loads_study
from discsqueal.study import LocalExecutor, SerialExecutor, run_study
from discsqueal.study.runner import plan, run_task

ROOT = Path(__file__).resolve().parents[1]


def study_text(seed: int = 0, band: str = "[4400, 4800]") -> str:
    return f"""
[study]
name = "test study"
disc = "{ROOT / 'examples/discs/five_bolt.toml'}"
conditions = "{ROOT / 'examples/conditions/paper_pad.toml'}"
samples = 3
seed = {seed}

[mesh]
size_mm = 30
boundary_size_mm = 6

[analysis]
band_hz = {band}
steps = 120
n_mode = false
critical_friction = false
element = "morley"

[[sweep]]
parameter = "friction"
values = [0.3, 0.6]

[[tolerance]]
kind = "hole_radius"
dR_mm = {{ distribution = "uniform", low = -2, high = 10 }}
"""


@pytest.fixture(scope="module")
def study_file(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("study") / "tiny.toml"
    p.write_text(study_text(), encoding="utf-8")
    return p


@pytest.fixture(scope="module")
def local_run(study_file, tmp_path_factory):
    from discsqueal.files.study import read_study
    from discsqueal.plotting import write_study_figures

    out = tmp_path_factory.mktemp("local")
    with LocalExecutor(workers=2) as ex:
        res = run_study(read_study(study_file), ex, out=out, figures=write_study_figures)
    return res


def _load(path) -> xr.Dataset:
    with xr.open_dataset(path) as ds:
        return ds.load()


def test_local_run_records_failures_and_solves_each_geometry_once(local_run):
    res = local_run
    assert len(res.records) == 6 and [r["i"] for r in res.records] == list(range(6))
    failed = [r["i"] for r in res.records if not r["ok"]]
    assert failed == [0, 3]  # replicate 0 at both grid points
    assert all(res.records[i]["error"].startswith("GeometryError: bolt_patterns[0] hole") for i in failed)
    keys = {r["key"] for r in res.records if r["ok"]}
    assert res.fe_solves == len(keys) == 2
    assert res.report.failed == 2 and res.report.doublets == ((4, 0),)
    for name in ("netcdf", "summary", "probability", "histograms", "sensitivity"):
        assert Path(res.files[name]).is_file()
    ds = _load(res.files["netcdf"])
    assert ds.sizes["sample"] == 6 and ds.sizes["input"] == 5
    assert list(ds["ok"].values) == [0, 1, 1, 0, 1, 1]
    assert str(ds["error"].values[0]).startswith("GeometryError")
    assert np.isnan(ds["floquet_exponent"].values[0, 0]) and np.isfinite(ds["floquet_exponent"].values[1, 0])
    assert list(ds["sample_friction"].values) == [0.3, 0.3, 0.3, 0.6, 0.6, 0.6]
    summary = json.loads(Path(res.files["summary"]).read_text())
    assert summary["failed"] == 2 and len(summary["doublets"]) == 2


def test_dask_local_cluster_gives_identical_results(local_run, study_file, tmp_path):
    import distributed  # a test dependency (pyproject [test] extra)
    from discsqueal.files.study import read_study
    from discsqueal.study import DaskExecutor

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        res = run_study(read_study(study_file), DaskExecutor(client=client), out=tmp_path)
    strip = lambda recs: [{k: v for k, v in r.items() if k != "seconds"} for r in recs]  # noqa: E731
    assert json.dumps(strip(res.records)) == json.dumps(strip(local_run.records))  # NaN-aware, exact floats
    xr.testing.assert_identical(_load(res.files["netcdf"]), _load(local_run.files["netcdf"]))


def test_dask_by_scheduler_address_on_the_cli(local_run, study_file, tmp_path, capsys):
    import distributed  # a test dependency (pyproject [test] extra)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1", protocol="tcp",
                                  dashboard_address=None) as cluster:
        code = main(["study", str(study_file), "--out", str(tmp_path), "--scheduler", cluster.scheduler_address,
                     "--json", "--quiet"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["fe_solves"] == 2
    xr.testing.assert_identical(_load(tmp_path / "samples.nc"), _load(local_run.files["netcdf"]))


def test_in_process_dask_worker_agrees_to_round_off(local_run, study_file, tmp_path):
    """A worker thread inside the client's process (``LocalCluster(processes=False)``) shares that process's
    BLAS, whose thread count OpenBLAS 0.3.30 does not always let threadpoolctl pin from a worker thread:
    its numbers agree with the process workers to round-off, not bit for bit (docs/studies.md)."""
    import distributed
    from discsqueal.files.study import read_study
    from discsqueal.study import DaskExecutor

    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, host="127.0.0.1",
                                  protocol="tcp", dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        res = run_study(read_study(study_file), DaskExecutor(client=client), out=tmp_path)
    a, b = _load(res.files["netcdf"]), _load(local_run.files["netcdf"])
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        x, y = a[name].values, b[name].values
        if x.dtype.kind == "f":  # error estimates are differences of close numbers: round-off of their terms
            np.testing.assert_allclose(x, y, rtol=1e-8, atol=1e-9 if "error" in name else 1e-12, equal_nan=True,
                                       err_msg=name)
        else:
            np.testing.assert_array_equal(x, y, err_msg=name)


def test_killed_run_resumes_to_the_same_results(local_run, study_file, tmp_path, capsys):
    out = tmp_path / "killed"
    journal = out / "journal.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "discsqueal.cli", "study", str(study_file), "--out", str(out),
                             "--workers", "1", "--quiet"], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    try:
        # header + the 2 geometry failures + the 2 samples of the first task
        while time.monotonic() < deadline and proc.poll() is None:
            if journal.exists() and journal.read_text().count("\n") >= 5:
                break
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    lines = journal.read_text().count("\n")
    assert 5 <= lines < 7, "the run was not killed part way"
    assert not (out / "samples.nc").exists()
    assert main(["study", str(study_file), "--out", str(out)]) == 2  # no silent overwrite
    assert "--resume" in capsys.readouterr().err
    code = main(["study", str(study_file), "--out", str(out), "--resume", "--json", "--quiet", "--workers", "2"])
    rep = json.loads(capsys.readouterr().out)
    assert code == 0 and rep["resumed"] == lines - 1 and rep["computed"] == 7 - lines
    assert rep["fe_solves"] == 1  # only the unfinished geometry
    xr.testing.assert_identical(_load(out / "samples.nc"), _load(local_run.files["netcdf"]))


def test_resume_of_a_changed_study_is_refused(local_run, tmp_path, capsys):
    p = tmp_path / "other.toml"
    p.write_text(study_text(seed=5), encoding="utf-8")
    code = main(["study", str(p), "--out", str(local_run.out), "--resume"])
    err = capsys.readouterr().err
    assert code == 2 and "different study" in err and err.count("\n") == 1


def test_worker_side_failure_is_recorded_and_does_not_stop_the_study(tmp_path):
    study = loads_study(study_text(band="[10, 20]"), source=str(tmp_path / "nomodes.toml"))  # no mode in the band
    res = run_study(study, SerialExecutor(), out=tmp_path, write=False)
    assert len(res.records) == 6 and not any(r["ok"] for r in res.records)
    assert all("analysis.band_hz" in r["error"] for r in res.records if r["key"] is not None)
    assert res.report.doublets == () and res.report.failed == 6


def test_fe_stage_is_cached_per_worker_process(study_file):
    from discsqueal.files.study import read_study
    from discsqueal.study import runner

    runner._FE_CACHE.clear()
    _, _, tasks = plan(read_study(study_file))
    assert len(tasks) == 2 and all(len(t.variants) == 2 for t in tasks)
    first, again = run_task(tasks[0]), run_task(tasks[0])
    assert first["fe_solves"] == 1 and again["fe_solves"] == 0
    assert json.dumps(first["records"][0]["verdicts"]) == json.dumps(again["records"][0]["verdicts"])


@pytest.mark.slow
def test_example_tolerance_study_headline(tmp_path):
    """The first 2 of the example's 32 samples (a replicate's draws do not depend on the sample count)."""
    from discsqueal.files.study import read_study

    study = read_study(ROOT / "examples/studies/five_bolt_tolerance.toml").with_(samples=2)
    res = run_study(study, LocalExecutor(workers=2), out=tmp_path, write=False)
    st = {s.n: s for s in res.report.of(0)}
    assert set(st) == {4, 5} and res.fe_solves == 2
    assert st[4].unstable == 2  # docs/studies.md: n = 4 squeals in 32 of 32 samples at mu = 0.5 +- 0.05


def test_in_process_fe_cache_keeps_morphed_and_meshed_anew_apart(tmp_path):
    """A study run with --morph and then without in one process: the second solves its geometries anew (the
    morphed stages, which differ within the mesh error, are cached under their own key) and gives the numbers
    of a run in a fresh cache."""
    from discsqueal.files.study import read_study
    from discsqueal.study import runner

    p = tmp_path / "small.toml"
    p.write_text(study_text().replace("low = -2, high = 10", "low = -0.05, high = 0.05"), encoding="utf-8")
    study = read_study(p)
    runner._FE_CACHE.clear()  # noqa: SLF001
    fresh = run_study(study, SerialExecutor(), out=tmp_path / "fresh", write=False)
    runner._FE_CACHE.clear()  # noqa: SLF001
    morphed = run_study(study, SerialExecutor(), out=tmp_path / "morphed", write=False, morph=True)
    anew = run_study(study, SerialExecutor(), out=tmp_path / "anew", write=False)
    assert morphed.fe_solves == anew.fe_solves == fresh.fe_solves == 3
    strip = [json.dumps([{k: v for k, v in r.items() if k != "seconds"} for r in res.records])  # NaN-safe
             for res in (fresh, anew, morphed)]
    assert strip[1] == strip[0] and strip[2] != strip[0]
