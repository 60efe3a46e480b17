"""`sinsim.apply_errors` against `sinsim imu`, and `sinsim.navigate` against the navigation of a run."""

import numpy as np
import pandas as pd
import pytest

import sinsim

from test_run import CAR, READ_EXACT


def test_apply_errors_equals_sinsim_imu(cli, tmp_path):
    r = sinsim.run(CAR, seed=3)
    ideal = tmp_path / "ideal.csv"
    r.imu_ideal.to_csv(ideal, index=False, float_format=None)
    # The CSV pandas writes holds every f64 exactly (repr), so both read the same increments.
    scenario = tmp_path / "car.toml"
    scenario.write_text(CAR)
    out = tmp_path / "imu.csv"
    cli("imu", ideal, "--scenario", scenario, "--out", out, "--seed", 8)
    want = pd.read_csv(out, **READ_EXACT)
    got = sinsim.apply_errors(pd.read_csv(ideal, **READ_EXACT), scenario, seed=8)
    pd.testing.assert_frame_equal(got, want, check_exact=True)
    # The same errors as a run's own imu table with the run's seed (every sample kept; to rounding: the
    # run knows each sample's interval exactly, the table only its times).
    full = sinsim.run(CAR.replace("rate_hz = 20.0", "decimate = 1"), seed=3)
    again = sinsim.apply_errors(full.imu_ideal, sinsim.Scenario.from_toml(CAR), seed=3)
    np.testing.assert_allclose(again.to_numpy(), full.imu.to_numpy(), rtol=1e-9, atol=1e-15)


def test_navigate_reproduces_the_run_navigation():
    # The run's navigator and sinsim.navigate on the run's measured increments from the truth at t = 0:
    # the same algorithm, so the same solution (to the rounding of the start's degrees).
    text = CAR.replace("[gnss]\npreset = \"rtk\"\noutages = [[20.0, 30.0]]\n[fusion]\nsmoother = true\n"
                       "draw_initial_error = true\n", "").replace("rate_hz = 20.0", "decimate = 1")
    r = sinsim.run(text, seed=1)
    nav = sinsim.navigate(r.imu, r.truth.iloc[0], subsamples=2)
    assert list(nav.columns) == sinsim.TRUTH_COLUMNS
    assert len(nav) == len(r.nav)
    np.testing.assert_allclose(nav.t_s, r.nav.t_s, rtol=0, atol=1e-12)
    for c in ("lat_deg", "lon_deg"):
        np.testing.assert_allclose(nav[c], r.nav[c], rtol=0, atol=1e-10)  # 1e-10° ≈ 0.01 mm
    for c in ("h_m", "vE_mps", "vN_mps", "vU_mps"):
        np.testing.assert_allclose(nav[c], r.nav[c], rtol=0, atol=1e-6)
    for c in ("pitch_deg", "roll_deg", "yaw_deg"):
        np.testing.assert_allclose(nav[c], r.nav[c], rtol=0, atol=1e-9)
    # Navigating ideal increments closes on the truth (the navigator is exact on this car to well below
    # a millimetre), which an error in the call would not.
    ideal = sinsim.navigate(r.imu_ideal, r.truth.iloc[0])
    truth = r.truth.iloc[::2].reset_index(drop=True)
    east = (ideal.lon_deg - truth.lon_deg).abs().max() * 111e3
    assert east < 1e-3


def test_bad_increments_and_init_raise_valueerror():
    r = sinsim.run(CAR)
    with pytest.raises(ValueError, match="allowed: 7"):
        sinsim.navigate(np.zeros((10, 5)), r.truth.iloc[0])
    bad = r.imu.copy()
    bad.loc[5, "t_s"] = bad.loc[4, "t_s"]
    with pytest.raises(ValueError, match="row 5: time .* does not increase"):
        sinsim.navigate(bad, r.truth.iloc[0])
    with pytest.raises(ValueError, match="init has no 'yaw_deg'"):
        sinsim.navigate(r.imu, r.truth.iloc[0].drop("yaw_deg"))
    with pytest.raises(ValueError, match="subsamples = 9; allowed: 1 to 6"):
        sinsim.navigate(r.imu, r.truth.iloc[0], subsamples=9)
    # A height no vehicle reaches navigated to NaN; an increment no sensor gives too.
    high = r.truth.iloc[0].copy()
    high["h_m"] = 1e300
    with pytest.raises(ValueError, match="init h_m = 1e300; allowed"):
        sinsim.navigate(r.imu, high)
    wild = r.imu.copy()
    wild.loc[7, "dtheta_x_rad"] = 1e300
    with pytest.raises(ValueError, match="row 7: an angular rate of"):
        sinsim.navigate(wild, r.truth.iloc[0])
    with pytest.raises(ValueError, match="no column 'dv_z_mps'"):
        sinsim.apply_errors(r.imu_ideal.drop(columns="dv_z_mps"), CAR)


def test_write_imu_round_trips_through_every_format(tmp_path):
    r = sinsim.run(CAR, seed=2)
    for fmt, name in (("csv", "imu.csv"), ("kfgins", "imu.txt")):
        p = tmp_path / name
        sinsim.write_imu(r.imu, p, format=fmt)
        back = sinsim.read_imu(p, format=fmt)
        # The increments come back exactly (shortest round-trip text); KF-GINS's axes are swapped back.
        np.testing.assert_array_equal(back.to_numpy(), r.imu.to_numpy())
    with pytest.raises(ValueError, match="allowed: csv, parquet, kfgins"):
        sinsim.write_imu(r.imu, tmp_path / "x.mat", format="mat")
    with pytest.raises(ValueError, match="a csv file's name ends in .csv"):
        sinsim.write_imu(r.imu, tmp_path / "x.txt", format="csv")
    assert not (tmp_path / "x.mat").exists()


def test_write_imu_parquet_reads_in_pandas(tmp_path):
    pytest.importorskip("pyarrow")
    r = sinsim.run(CAR, seed=2)
    p = tmp_path / "imu.parquet"
    sinsim.write_imu(r.imu, p, format="parquet")
    pd.testing.assert_frame_equal(pd.read_parquet(p), r.imu, check_exact=True)
