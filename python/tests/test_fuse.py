"""`sinsim.fuse` against `sinsim fuse` on the files of a simulated run: the same fused and smoothed
tables, value for value, and the same summary."""

import json
import os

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
    for key in ("imu", "gnss", "truth", "reference", "start", "files", "wall_s", "peak_rss_bytes",
                "format", "model"):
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
    with pytest.raises(ValueError, match="init and align both give the start"):
        sinsim.fuse(r.imu, r.gnss, CAR, init=r.truth.iloc[0], align="gnss")
    with pytest.raises(ValueError, match="allowed"):
        sinsim.fuse(r.imu, r.gnss, CAR, align="static")
    with pytest.raises(ValueError, match="truth has no column 'yaw_deg'"):
        sinsim.fuse(r.imu, r.gnss, CAR, truth=r.truth.drop(columns="yaw_deg"))
    bad = r.truth.copy()
    bad.loc[3, "lat_deg"] = 95.0
    with pytest.raises(ValueError, match="truth row 3 lat_deg = 95"):
        sinsim.fuse(r.imu, r.gnss, CAR, truth=bad)
    with pytest.raises(ValueError, match="gnss is empty"):
        sinsim.fuse(r.imu, "", CAR, init=r.truth.iloc[0])
    with pytest.raises(ValueError, match="<gnss>"):
        sinsim.fuse(r.imu, "t_s,x\n1,2\n", CAR, init=r.truth.iloc[0])


def test_fuse_applies_outages_and_compares_a_sparse_reference_where_it_is():
    """Outages remove the fixes strictly inside them (counted in the summary); a reference at a fifth of
    the stored rows' rate is interpolated to every stored row inside its span, and its RMS is that of
    the full reference within 1 % (the interpolation's error is millimetres on this motion)."""
    r = sinsim.run(CAR, seed=6)
    full = sinsim.fuse(r.imu, r.gnss, CAR, truth=r.truth)
    sparse = sinsim.fuse(r.imu, r.gnss, CAR, truth=r.truth.iloc[::5])
    a, b = full.summary["rms_filter"]["horizontal_m"], sparse.summary["rms_filter"]["horizontal_m"]
    assert abs(a - b) < 0.01 * a, (a, b)
    assert sparse.summary["rows_compared"] >= full.summary["rows_compared"] - 5
    t = r.gnss.t_s
    cut = sinsim.fuse(r.imu, r.gnss, CAR, truth=r.truth, outages=[[2.0, 4.0]])
    assert cut.summary["fixes_in_outages"] == int(((t > 2.0) & (t < 4.0)).sum())
    assert [2.0, 4.0] in cut.summary["outages"]


def test_read_imu_maps_axes_and_clock(tmp_path):
    """`read_imu(axes=…, time_offset_s=…)`: a file whose x points forward and y left is read into the
    body frame exactly (a signed permutation: body x = −file y, body y = file x), its times shifted."""
    r = sinsim.run(CAR, seed=6)
    path = tmp_path / "imu.csv"
    sinsim.write_imu(r.imu, path)
    got = sinsim.read_imu(path, axes="forward,left,up", time_offset_s=1.5)
    want = r.imu.copy()
    for kind in ("dtheta", "dv"):
        unit = "rad" if kind == "dtheta" else "mps"
        x, y = f"{kind}_x_{unit}", f"{kind}_y_{unit}"
        want[x], want[y] = -r.imu[y], r.imu[x]
    want["t_s"] = r.imu.t_s + 1.5
    pd.testing.assert_frame_equal(got, want, check_exact=True)
    with pytest.raises(ValueError, match="left-handed"):
        sinsim.read_imu(path, axes="forward,right,up")


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero here")
def test_endless_files_and_seeds_out_of_range_raise_value_errors():
    """A file without line ends is refused at its first megabyte (it killed the interpreter); a
    scenario file is read up to 16 MiB; a seed beyond what a scenario file holds is refused."""
    with pytest.raises(ValueError, match="a line longer than 1 MiB"):
        sinsim.read_imu("/dev/zero")
    with pytest.raises(ValueError, match="larger than 16 MiB"):
        sinsim.Scenario.from_file("/dev/zero")
    with pytest.raises(ValueError, match="allowed: 0 to 9223372036854775807"):
        sinsim.run(CAR, seed=2**63)
