"""`sinsim.fuse` against `sinsim fuse` on the files of a simulated run: the same fused and smoothed
tables, value for value, and the same summary."""

import json

import numpy as np
import pandas as pd
import pytest

import sinsim

from test_run import CAR, READ_EXACT


def test_fuse_equals_sinsim_fuse(cli, tmp_path):
    r = sinsim.run(CAR, seed=6)
    files = {}
    for name in ("imu", "gnss", "truth"):
        files[name] = tmp_path / f"{name}.csv"
        getattr(r, name).to_csv(files[name], index=False)
    model = tmp_path / "car.toml"
    model.write_text(CAR)
    out = tmp_path / "fuse"
    cli("fuse", "--imu", files["imu"], "--gnss", files["gnss"], "--truth", files["truth"],
        "--model", model, "--out", out, "--no-plots")
    got = sinsim.fuse(r.imu, r.gnss, CAR, truth=r.truth)
    for name in ("fused", "fused_errors", "smoothed", "smoothed_errors"):
        want = pd.read_csv(out / f"{name}.csv", **READ_EXACT)
        pd.testing.assert_frame_equal(getattr(got, name), want, check_exact=True, obj=name)
    summary = json.loads((out / "summary.json").read_text())
    for key in ("imu", "gnss", "truth", "files", "wall_s", "peak_rss_bytes", "format", "model"):
        summary.pop(key, None)
        got.summary.pop(key, None)
    assert got.summary == summary
    # The filter on the run's own files is the run's own filter: its errors are small against RTK.
    assert got.fused_errors.pos_horizontal_m.max() < 1.0
    # A path to the fix file works the same as the DataFrame.
    again = sinsim.fuse(r.imu, files["gnss"], CAR, truth=r.truth)
    pd.testing.assert_frame_equal(again.fused, got.fused, check_exact=True)


def test_fuse_refuses_bad_input():
    r = sinsim.run(CAR, seed=6)
    with pytest.raises(ValueError, match="give the initial state"):
        sinsim.fuse(r.imu, r.gnss, CAR)
    with pytest.raises(ValueError, match="truth has no column 'yaw_deg'"):
        sinsim.fuse(r.imu, r.gnss, CAR, truth=r.truth.drop(columns="yaw_deg"))
    with pytest.raises(ValueError, match="<gnss>"):
        sinsim.fuse(r.imu, "t_s,x\n1,2\n", CAR, init=r.truth.iloc[0])
