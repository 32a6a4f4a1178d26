"""A tolerance study of a million manufactured cars on a dask.distributed cluster: every design
parameter of the file's [tolerance] table drawn uniformly in its band (as `ridehold eval
--tolerance` draws them), J1, J2, the ISO 2631-1 total and the front travel of each car by the
vectorised evaluator, then the mean, the standard deviation, the 95th percentile and the yield
against a travel limit.

    python examples/python/dask_tolerance.py                      # a LocalCluster, 10^6 cars
    python examples/python/dask_tolerance.py --samples 20000 --workers 2
    python examples/python/dask_tolerance.py --scheduler tcp://10.0.0.5:8786

It prints one line per index and the yield.
"""

from __future__ import annotations

import argparse
import os
import time
import tomllib
from typing import Dict, List, Tuple

import numpy as np

DEFAULT_FILE = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "studies", "full-car-duty-cycle.toml"
)
# the front left wheel's RMS travel [m] whose yield is counted
TRAVEL = "suspension_deflection.front_left"


def tolerances(path: str) -> Dict[str, float]:
    """The file's [tolerance] table: parameter name to relative spread."""
    with open(path, "rb") as f:
        return dict(tomllib.load(f)["tolerance"])


def evaluate_block(path: str, names: List[str], block: np.ndarray) -> np.ndarray:
    """J1, J2, the ISO 2631-1 total and the front travel of every row of `block` (one task):
    the vehicle file is read on the worker, so nothing but the path and the numbers travels."""
    import ridehold

    car = ridehold.Vehicle.from_toml(path)
    return car.evaluator(names, weighted=True, outputs=[TRAVEL]).evaluate(block)


def cars(nominal: np.ndarray, spread: np.ndarray, count: int, seed: int) -> np.ndarray:
    """`count` cars, each parameter uniform in nominal (1 +- spread)."""
    u = np.random.default_rng(seed).random((count, len(nominal)))
    return nominal * (1.0 + spread * (2.0 * u - 1.0))


def study(client, path: str = DEFAULT_FILE, count: int = 1_000_000, block: int = 50_000, seed: int = 1) -> np.ndarray:
    """The rows [J1, J2, ISO total, travel] of `count` cars, in blocks of `block` on the cluster."""
    import ridehold

    spreads = tolerances(path)
    names = sorted(spreads)
    values = ridehold.Vehicle.from_toml(path).parameters()
    nominal = np.array([values[n] for n in names])
    spread = np.array([spreads[n] for n in names])
    futures = []
    for k, start in enumerate(range(0, count, block)):
        x = cars(nominal, spread, min(block, count - start), seed + k)
        futures.append(client.submit(evaluate_block, path, names, x, pure=False))
    return np.concatenate(client.gather(futures))


def summary(rows: np.ndarray, limit: float) -> Tuple[Dict[str, Tuple[float, float, float]], float]:
    """(mean, standard deviation, 95th percentile by nearest rank) of each index, and the share of
    cars whose front travel is within `limit`."""
    stats = {}
    for i, name in enumerate(["j1", "j2", "iso2631"]):
        v = rows[:, i]
        stats[name] = (float(v.mean()), float(v.std(ddof=1)), float(np.percentile(v, 95, method="inverted_cdf")))
    return stats, float(np.mean(rows[:, 3] <= limit))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scheduler", help="a dask scheduler address; default: a LocalCluster")
    parser.add_argument("--samples", type=int, default=1_000_000)
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster workers")
    parser.add_argument("--file", default=DEFAULT_FILE, help="a vehicle file with a [tolerance] table")
    parser.add_argument("--travel", type=float, default=0.0055, help=f"the limit on {TRAVEL} [m]")
    args = parser.parse_args()

    from dask.distributed import Client, LocalCluster

    if args.scheduler:
        client, cluster = Client(args.scheduler), None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    start = time.perf_counter()
    rows = study(client, path=os.path.abspath(args.file), count=args.samples)
    elapsed = time.perf_counter() - start
    stats, share = summary(rows, args.travel)
    print(f"{len(rows)} cars in {elapsed:.1f} s on {len(client.scheduler_info()['workers'])} workers")
    for name, (mean, std, p95) in stats.items():
        print(f"  {name}: mean {mean:.6g}, std {std:.3g}, p95 {p95:.6g}")
    print(f"  yield: {100 * share:.2f} % with {TRAVEL} <= {args.travel} m")
    client.close()
    if cluster is not None:
        cluster.close()


if __name__ == "__main__":
    main()
