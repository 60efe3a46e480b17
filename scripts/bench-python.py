"""Benchmarks of the Python package (figures in docs/benchmarks.md):

- `sinsim.run` on the paper scenario (every table in memory, and with `[output] files = []`), beside the
  `sinsim run` command with and without files;
- a Monte Carlo on a local Dask cluster of two worker processes against the same in one process, and
  the cost of a Dask shard (64 one-run shards of a 2-second scenario).

    pip install ./python "dask[distributed]"     # a release build
    cargo build --release -p sinsim-cli
    python scripts/bench-python.py
"""

import pathlib
import subprocess
import tempfile
import time

import sinsim

ROOT = pathlib.Path(__file__).resolve().parents[1]
CLI = ROOT / "target" / "release" / "sinsim"


def best(f, n=5):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    paper_text = (ROOT / "examples" / "paper.toml").read_text()
    paper = sinsim.Scenario.from_toml(paper_text)
    no_files = sinsim.Scenario.from_toml(paper_text + "\n[output]\nfiles = []\n")
    print(f"sinsim.run(paper), all tables:  {best(lambda: sinsim.run(paper)):.3f} s")
    print(f"sinsim.run(paper), no tables:   {best(lambda: sinsim.run(no_files)):.3f} s")
    if CLI.exists():
        with tempfile.TemporaryDirectory() as d:
            p = pathlib.Path(d) / "paper-nofiles.toml"
            p.write_text(paper_text + "\n[output]\nfiles = []\n")
            run = lambda s: subprocess.run([CLI, "run", s, "--out", pathlib.Path(d) / "o", "--no-plots"],
                                           check=True, capture_output=True)
            print(f"sinsim run paper.toml, files:   {best(lambda: run(ROOT / 'examples' / 'paper.toml')):.3f} s")
            print(f"sinsim run, files = []:         {best(lambda: run(p)):.3f} s")

    from dask.distributed import Client, LocalCluster

    car = sinsim.Scenario.example("car-gnss")
    t_local = best(lambda: sinsim.montecarlo(car, runs=16, seed=1), n=1)
    print(f"montecarlo(car-gnss, 16 runs), one process: {t_local:.2f} s")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c, \
            Client(c) as client:
        sinsim.montecarlo(car, runs=2, seed=1, client=client, shards=2)  # the workers import sinsim
        local = sinsim.montecarlo(car, runs=16, seed=1)
        for shards in (2, 4, 16):
            t = time.perf_counter()
            d = sinsim.montecarlo(car, runs=16, seed=1, client=client, shards=shards)
            print(f"  on Dask, 2 workers, {shards:2d} shards: {time.perf_counter() - t:.2f} s "
                  f"(identical: {d.equals(local)})")
        tiny = sinsim.Scenario.from_toml('name = "tiny"\n[initial]\nlat_deg = 30\nlon_deg = 100\n'
                                         '[imu]\nrate_hz = 10.0\n[[segment]]\nkind = "static"\n'
                                         'duration_s = 2.0\n')
        t64 = best(lambda: sinsim.montecarlo(tiny, runs=64, seed=1, client=client, shards=64), n=3)
        t0 = best(lambda: sinsim.montecarlo(tiny, runs=64, seed=1), n=3)
        print(f"  a Dask shard costs about {1000 * (t64 - t0) / 64:.1f} ms "
              f"(64 one-run shards {t64:.3f} s, in one process {t0:.3f} s)")


if __name__ == "__main__":
    main()
