"""Speed-up of brdfkit.dask.fit_many on 2 workers over 1, on a batch of 48
fits (16 synthetic Cook–Torrance tables × 3 models), each on a
LocalCluster(processes=True, threads_per_worker=1). Prints both times and
the ratio. Run: python python/tests/bench_dask_speedup.py (after
`pip install ./python[dask]`; needs target/release/brdfkit). Each fit also
runs rayon threads of its own; RAYON_NUM_THREADS=1 keeps one worker on one
core, so that the ratio measures the workers."""

import os
import sys
import tempfile
import time
from pathlib import Path

import distributed

import brdfkit
import brdfkit.dask

sys.path.insert(0, str(Path(__file__).parent))
from conftest import Cli, without_timing  # noqa: E402

MODELS = ["lambert", "phong", "cook-torrance"]


def timed(n_workers, inputs):
    with distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        client.submit(sum, [1]).result()  # workers up
        t0 = time.perf_counter()
        res = brdfkit.dask.fit_many(inputs, MODELS, client)
        return time.perf_counter() - t0, res


def main():
    cli = Cli()
    with tempfile.TemporaryDirectory() as d:
        inputs = [cli.synth(Path(d) / f"t{k:02d}.csv", "cook-torrance",
                            f"rho_d=0.1:0.2:0.3,rho_s=0.5,m={0.05 + 0.03 * k},f0=0.04", 40000, k)
                  for k in range(16)]
        t1, r1 = timed(1, inputs)
        t2, r2 = timed(2, inputs)
    assert [without_timing(r.to_dict()) for r in r1] == [without_timing(r.to_dict()) for r in r2]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"{len(r1)} fits: 1 worker {t1:.2f} s, 2 workers {t2:.2f} s, speed-up {t1 / t2:.2f}x "
          f"({os.cpu_count()} CPUs, load average {load:.1f}, "
          f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'unset')})")


if __name__ == "__main__":
    main()
