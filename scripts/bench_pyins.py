#!/usr/bin/env python3
"""pyins (PyPI `python-ins`) beside sinsim on the same work, in one run on one machine.

The work: strapdown navigation of the paper scenario's ideal increments (780 s at 200 Hz, 156 000
samples, 86 segments), one increment per update with the previous-sample coning/sculling correction
(pyins' algorithm; sinsim's `subsamples = 1, variant = "one-plus-previous"`). Both navigate in memory:
pyins' numba-compiled `integrate` after a warm-up call (so JIT compilation is not counted), sinsim's
`bench` navigation stage. Also reported: pyins' increment preprocessing (`compute_increments_from_imu`),
and each tool's final horizontal position error against sinsim's exact truth, to show the runs did the
same work.

Usage: python3 scripts/bench_pyins.py [path/to/sinsim]   (default target/release/sinsim)
Needs: pip install python-ins pandas pyarrow
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
import pandas as pd
import pyins.strapdown as sd

SINSIM = sys.argv[1] if len(sys.argv) > 1 else "target/release/sinsim"
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REPEAT = 5


def scenario_one_plus_previous(tmp):
    text = open(os.path.join(ROOT, "examples", "paper.toml")).read()
    text = text.replace('preset = "paper"', 'preset = "ideal"')
    text += '\n[nav]\nsubsamples = 1\nvariant = "one-plus-previous"\n'
    path = os.path.join(tmp, "paper-1pp.toml")
    open(path, "w").write(text)
    return path


def main():
    tmp = tempfile.mkdtemp(prefix="sinsim-pyins-")
    scen = scenario_one_plus_previous(tmp)
    out = os.path.join(tmp, "out")
    subprocess.run([SINSIM, "run", scen, "--no-plots", "--format", "parquet", "--out", out],
                   check=True, stdout=subprocess.DEVNULL)
    truth = pd.read_parquet(os.path.join(out, "truth.parquet"))
    imu = pd.read_parquet(os.path.join(out, "imu_ideal.parquet"))
    sinsim_final = json.load(open(os.path.join(out, "summary.json")))["final"]

    # sinsim's body axes are right-forward-up, its navigation frame east-north-up, yaw counter-clockwise;
    # pyins' are forward-right-down, north-east-down, heading clockwise.
    frd = lambda x, y, z: np.column_stack([y, x, -z])
    gyro = frd(imu.dtheta_x_rad, imu.dtheta_y_rad, imu.dtheta_z_rad)
    accel = frd(imu.dv_x_mps, imu.dv_y_mps, imu.dv_z_mps)
    # pyins wants a "before" sample for increment sensors: zeros at t = 0 (the coning term of the first
    # update then vanishes, as in sinsim's first update).
    t = np.concatenate([[0.0], imu.t_s.values])
    data = np.vstack([np.zeros((1, 6)), np.hstack([gyro, accel])])
    imu_df = pd.DataFrame(data, index=t, columns=sd.GYRO_COLS + sd.ACCEL_COLS)
    t0 = truth.iloc[0]
    pva = pd.Series({"lat": t0.lat_deg, "lon": t0.lon_deg, "alt": t0.h_m,
                     "VN": t0.vN_mps, "VE": t0.vE_mps, "VD": -t0.vU_mps,
                     "roll": t0.roll_deg, "pitch": t0.pitch_deg, "heading": -t0.yaw_deg})

    inc_times, nav_times = [], []
    increments = sd.compute_increments_from_imu(imu_df, "increment")
    sd.Integrator(pva).integrate(increments.iloc[:100])  # numba warm-up (compilation)
    for _ in range(REPEAT):
        a = time.perf_counter()
        increments = sd.compute_increments_from_imu(imu_df, "increment")
        b = time.perf_counter()
        traj = sd.Integrator(pva).integrate(increments)
        c = time.perf_counter()
        inc_times.append(b - a)
        nav_times.append(c - b)
    n = len(increments)
    last, tr = traj.iloc[-1], truth.iloc[-1]
    r_earth = 6378137.0
    d_n = math.radians(last.lat - tr.lat_deg) * r_earth
    d_e = math.radians(last.lon - tr.lon_deg) * r_earth * math.cos(math.radians(tr.lat_deg))
    pyins_h = math.hypot(d_n, d_e)

    bench = subprocess.run([SINSIM, "bench", scen, "--repeat", str(REPEAT)], check=True,
                           capture_output=True, text=True).stdout
    m = re.search(r"navigation, exact rotation\s+([0-9.]+) M updates/s", bench)
    sinsim_rate = float(m.group(1)) * 1e6

    med = lambda v: sorted(v)[len(v) // 2]
    pyins_rate = n / med(nav_times)
    print(f"paper scenario, ideal increments, {n} updates (1 sample each), median of {REPEAT}")
    print(f"  pyins {getattr(sd, '__version__', '')}compute_increments_from_imu: {n / med(inc_times) / 1e6:.3f} M samples/s")
    print(f"  pyins Integrator.integrate:            {pyins_rate / 1e6:.3f} M updates/s "
          f"({med(nav_times):.3f} s), final horizontal error {pyins_h:.3f} m")
    print(f"  sinsim navigation (same algorithm):    {sinsim_rate / 1e6:.3f} M updates/s "
          f"({n / sinsim_rate:.3f} s), final horizontal error {sinsim_final['pos_horizontal_m']:.3f} m")
    print(f"  ratio sinsim / pyins: {sinsim_rate / pyins_rate:.1f}x")


if __name__ == "__main__":
    main()
