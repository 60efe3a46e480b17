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
