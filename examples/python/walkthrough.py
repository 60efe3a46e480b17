"""A walk through sinsim from Python: the paper's flight, its errors plotted, a scenario edited in code,
and a Monte Carlo, on this machine or on a Dask cluster.

    pip install ./python matplotlib        # from the repository root
    python examples/python/walkthrough.py  # writes walkthrough-errors.png and walkthrough-mc.png
    python examples/python/walkthrough.py --dask tcp://scheduler:8786
"""

import argparse

import sinsim


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dask", metavar="ADDRESS", help="a Dask scheduler to run the Monte Carlo on")
    ap.add_argument("--runs", type=int, default=50, help="Monte Carlo runs (default 50)")
    args = ap.parse_args()

    # 1. The paper's experiment: 780 s, 86 segments, 200 Hz, the sensor errors of its Table 1.
    paper = sinsim.Scenario.example("paper")
    r = sinsim.run(paper, seed=0)
    print(r)
    final = r.summary["final"]
    print(f"after {final['t_s']:.0f} s: horizontal error {final['pos_horizontal_m']:.1f} m")

    # 2. Its errors, as the files' columns.
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        plt = None
        print("matplotlib is not installed: no figures")
    if plt is not None:
        fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        r.errors.plot(x="t_s", y=["pos_E_m", "pos_N_m", "pos_U_m"], ax=ax[0])
        ax[0].set_ylabel("position error [m]")
        r.errors.plot(x="t_s", y=["att_pitch_deg", "att_roll_deg", "att_yaw_deg"], ax=ax[1])
        ax[1].set_ylabel("attitude error [°]")
        ax[1].set_xlabel("time [s]")
        fig.savefig("walkthrough-errors.png", dpi=120)

    # 3. A scenario edited in code: the same flight with a navigation-grade IMU. Every value is checked
    #    as in a file (a ValueError says what is allowed).
    better = paper.replace(imu={"rate_hz": 200.0, "preset": "navigation"})
    rb = sinsim.run(better, seed=0)
    print(f"navigation grade: {rb.summary['final']['pos_horizontal_m']:.2f} m after 780 s")

    # 4. A Monte Carlo of the car with GNSS: mean and σ of every error, and the filter's NEES.
    client = None
    if args.dask:
        from dask.distributed import Client

        client = Client(args.dask)
    stats = sinsim.montecarlo(sinsim.Scenario.example("car-gnss"), runs=args.runs, seed=1, client=client)
    print(stats[["t_s", "pos_horizontal_m_mean", "pos_horizontal_m_std"]].tail(3))
    nees = stats.attrs["nees"]
    print(f"mean position NEES {nees.nees_pos.mean():.2f} (3 for an honest filter)")
    if plt is not None:
        fig, ax = plt.subplots(figsize=(9, 4))
        t, m, s = stats.t_s, stats.pos_horizontal_m_mean, stats.pos_horizontal_m_std
        ax.plot(t, m, label="mean")
        ax.fill_between(t, m - s, m + s, alpha=0.3, label="± σ")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("horizontal error, pure inertial [m]")
        ax.legend()
        fig.savefig("walkthrough-mc.png", dpi=120)


if __name__ == "__main__":
    main()
