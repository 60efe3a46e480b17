"""`sinsim.read_imu` and `sinsim.align` against `sinsim align` on the same data: the real laser-gyro log
when the shared data are here, and a simulated swaying base."""

import json
import pathlib

import numpy as np
import pandas as pd
import pytest

import sinsim

from test_run import READ_EXACT

ROOT = pathlib.Path(__file__).resolve().parents[2]
LASERGYRO = ROOT.parent / "shared" / "data" / "psins-lasergyro" / "lasergyro.imu"

SWAY = """
name = "sway"
seed = 2
[initial]
lat_deg = 34.0
lon_deg = 108.9
height_m = 400.0
yaw_deg = 50.0
[imu]
rate_hz = 100.0
preset = "navigation"
# The preset's biases as turn-on biases (drawn per run): the alignment's σ describes those (its filter
# carries the preset's Gauss-Markov biases as a random walk, and its yaw σ is then optimistic).
[imu.gyro]
bias_instability_dph = 0.0
turn_on_bias_dph = 0.003
[imu.accel]
bias_instability_ug = 0.0
turn_on_bias_ug = 25.0
[[segment]]
kind = "sway"
duration_s = 120.0
amplitude_deg = [1.0, 2.0, 0.5]
period_s = [6.0, 9.0, 13.0]
"""


def test_align_equals_sinsim_align_on_a_simulated_sway(cli, tmp_path):
    r = sinsim.run(SWAY)
    imu = tmp_path / "imu.csv"
    r.imu.to_csv(imu, index=False)
    out = tmp_path / "al"
    model = tmp_path / "sway.toml"
    model.write_text(SWAY)
    cli("align", "--imu", imu, "--at", "34,108.9,400", "--method", "kalman", "--model", model,
        "--out", out, "--no-plots")
    want = json.loads((out / "align.json").read_text())
    df = sinsim.read_imu(imu)
    pd.testing.assert_frame_equal(df, pd.read_csv(imu, **READ_EXACT), check_exact=True)
    got = sinsim.align(df, site=[34.0, 108.9, 400.0], method="kalman", model=SWAY)
    for k in ("method", "t_s", "pitch_deg", "roll_deg", "yaw_deg", "sigma_yaw_deg", "limits",
              "gyro_bias_dph", "accel_bias_ug", "heading_observable"):
        assert got[k] == want[k], k
    # Against the truth at the end: within 3σ on every axis.
    truth = r.truth.iloc[-1]
    for axis in ("pitch", "roll", "yaw"):
        err = got[f"{axis}_deg"] - truth[f"{axis}_deg"]
        assert abs(err) < 3 * got[f"sigma_{axis}_deg"], axis
    h = got["history"]
    # Once a second to the end, the yaw σ falling from its start (three times the coarse σ) as the Earth
    # rate is sensed (by a third at least in two minutes).
    assert h.t_s.iloc[-1] == pytest.approx(120.0) and len(h) > 100
    assert h.sigma_yaw_deg.iloc[-1] < 0.67 * h.sigma_yaw_deg.iloc[0]


def test_the_laser_gyro_log_reads_and_aligns():
    if not LASERGYRO.exists():
        pytest.skip(f"{LASERGYRO} is not here")
    imu = sinsim.read_imu(LASERGYRO)
    assert imu.attrs["site"][0] == pytest.approx(34.246048)
    assert len(imu) > 180_000 and np.isfinite(imu.to_numpy()).all()
    a = sinsim.align(imu, method="inertial")
    assert a["yaw_deg"] == pytest.approx(-90.6, abs=0.05)


def test_align_refuses_bad_input():
    r = sinsim.run(SWAY)
    with pytest.raises(ValueError, match="give site="):
        sinsim.align(r.imu)
    with pytest.raises(ValueError, match="method gnss aligns a moving vehicle"):
        sinsim.align(r.imu, site=[34, 108.9, 400], method="gnss")
    with pytest.raises(ValueError, match="latitude 89.5000° is beyond ±89°"):
        sinsim.align(r.imu, site=[89.5, 0, 0])
    with pytest.raises(ValueError, match="the data last 5.000 s; allowed: at least 10 s"):
        sinsim.align(r.imu, site=[34, 108.9, 400], duration_s=5.0)
    with pytest.raises(ValueError, match="format: "):
        sinsim.read_imu("x.csv", format="matlab")


def test_allan_equals_sinsim_allan_and_reads_the_noise_back(cli, tmp_path):
    # An hour at rest would be the textbook case; 10 minutes at 100 Hz of white noise alone suffice for
    # the ARW read off the τ^-1/2 slope: σ(τ) = N/√τ (IEEE Std 952), N the ARW set in the scenario.
    text = """
name = "still"
seed = 4
[initial]
lat_deg = 30.0
lon_deg = 100.0
[imu]
rate_hz = 100.0
[imu.gyro]
arw_dpsh = 0.1
[imu.accel]
vrw_mg_psqrthz = 0.05
[[segment]]
kind = "static"
duration_s = 600.0
"""
    r = sinsim.run(text)
    imu = tmp_path / "imu.csv"
    r.imu.to_csv(imu, index=False)
    out = tmp_path / "allan"
    cli("allan", imu, "--out", out)
    want = pd.read_csv(out / "allan.csv", **READ_EXACT)
    got = sinsim.allan(r.imu)
    pd.testing.assert_frame_equal(got, want, check_exact=True)
    terms = json.loads((out / "allan.json").read_text())
    assert got.attrs["terms"]["channels"] == terms["channels"]
    arw = got.attrs["terms"]["channels"]["gyro_x"]["random_walk_of_increments"]
    assert arw == pytest.approx(0.1, rel=0.1)


DRIVE = """
name = "drive-off"
seed = 9
[initial]
lat_deg = 34.0
lon_deg = 108.0
height_m = 400.0
yaw_deg = 137.0
[imu]
rate_hz = 100.0
preset = "tactical"
[gnss]
preset = "rtk"
rate_hz = 5.0
velocity_sigma_mps = [0.03, 0.03, 0.05]
[[segment]]
kind = "static"
duration_s = 10.0
[[segment]]
kind = "accelerate"
accel_mps2 = 1.5
to_speed_mps = 15.0
[[segment]]
kind = "turn"
direction = "left"
angle_deg = 90.0
duration_s = 10.0
roll_s = 1.0
[[segment]]
kind = "uniform"
duration_s = 20.0
"""


def test_in_motion_align_equals_sinsim_align_gnss(cli, tmp_path):
    r = sinsim.run(DRIVE)
    imu, gnss, model = tmp_path / "imu.csv", tmp_path / "gnss.csv", tmp_path / "drive.toml"
    r.imu.to_csv(imu, index=False)
    r.gnss.to_csv(gnss, index=False)
    model.write_text(DRIVE)
    out = tmp_path / "al"
    cli("align", "--imu", imu, "--gnss", gnss, "--model", model, "--out", out, "--no-plots")
    want = json.loads((out / "align.json").read_text())
    got = sinsim.align(r.imu, gnss=r.gnss, model=DRIVE)
    for k in ("method", "t_s", "pitch_deg", "roll_deg", "yaw_deg", "sigma_yaw_deg", "lat_deg"):
        assert got[k] == want[k], k
    assert got["method"] == "gnss"
    err = got["yaw_deg"] - r.truth.iloc[-1]["yaw_deg"]
    assert abs(err) < 3 * got["sigma_yaw_deg"] and abs(err) < 0.5
    with pytest.raises(ValueError, match="method kalman is a static method"):
        sinsim.align(r.imu, gnss=r.gnss, method="kalman")
