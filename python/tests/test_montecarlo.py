"""`sinsim.montecarlo` against `sinsim montecarlo`: the same scenario, runs and seed give statistics equal
value for value to its mc_stats.csv (and, with fusion, mc_fused_stats.csv and nees.csv)."""

import json

import numpy as np
import pandas as pd
import pytest

import sinsim

from test_run import CAR, READ_EXACT


def test_montecarlo_equals_the_cli(cli, tmp_path):
    path = tmp_path / "car.toml"
    path.write_text(CAR)
    out = tmp_path / "mc"
    cli("montecarlo", path, "--runs", 6, "--seed", 5, "--stat-rate-hz", 2, "--out", out, "--no-plots")
    got = sinsim.montecarlo(path, runs=6, seed=5, stat_rate_hz=2.0)
    want = pd.read_csv(out / "mc_stats.csv", **READ_EXACT)
    pd.testing.assert_frame_equal(got, want, check_exact=True)
    for key, name in (("fused", "mc_fused_stats.csv"), ("nees", "nees.csv"), ("nis", "nis.csv")):
        pd.testing.assert_frame_equal(
            got.attrs[key], pd.read_csv(out / name, **READ_EXACT), check_exact=True, obj=name
        )
    summary = json.loads((out / "mc_summary.json").read_text())
    for key in ("wall_s", "threads", "scenario"):
        summary.pop(key)
        got.attrs["summary"].pop(key)
    assert got.attrs["summary"] == summary
    assert np.isfinite(got.to_numpy()).all()
    # The spread of 6 runs is real: the horizontal error's σ grows over the run.
    assert got["pos_horizontal_m_std"].iloc[-1] > got["pos_horizontal_m_std"].iloc[1] > 0.0


def test_montecarlo_refuses_bad_arguments():
    with pytest.raises(ValueError, match="runs = 1; allowed: at least 2"):
        sinsim.montecarlo(CAR, runs=1)
    with pytest.raises(ValueError, match="stat_rate_hz = 0; allowed: > 0"):
        sinsim.montecarlo(CAR, runs=2, stat_rate_hz=0.0)


def test_shards_merge_to_the_single_process_result():
    # Exact sums: any split of the runs merges into the same bits.
    import sinsim._sinsim as native

    s = sinsim.Scenario.from_toml(CAR)
    whole = sinsim.montecarlo(s, runs=5, seed=2, stat_rate_hz=2.0)
    for m in (2, 5, 7):
        parts = [native.montecarlo_part(s.to_toml(), s.origin, 5, k, m, 2, 2.0) for k in range(m)]
        files = native.montecarlo_merge(parts[::-1])
        merged = sinsim._csv(files["mc_stats.csv"])
        pd.testing.assert_frame_equal(merged, whole, check_exact=True, obj=f"{m} shards")


def test_dask_local_cluster_gives_the_same_statistics():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        s = sinsim.Scenario.from_toml(CAR)
        local = sinsim.montecarlo(s, runs=6, seed=3, stat_rate_hz=2.0)
        on_dask = sinsim.montecarlo(s, runs=6, seed=3, stat_rate_hz=2.0, client=client)
        pd.testing.assert_frame_equal(on_dask, local, check_exact=True)
        for key in ("fused", "nees", "nis"):
            pd.testing.assert_frame_equal(on_dask.attrs[key], local.attrs[key], check_exact=True)
        assert on_dask.attrs["summary"]["runs"] == 6


def test_parts_that_cannot_make_statistics_raise_value_errors():
    """A Monte Carlo of fewer than two runs, as a part or merged, is refused (it raised PanicException)."""
    toml = sinsim.Scenario.example("car").to_toml()
    with pytest.raises(ValueError, match="runs = 0; allowed: at least 2"):
        sinsim._sinsim.montecarlo_part(toml, "car", 0, 0, 1)
