"""Independent reference for tests/constraints.rs: SciPy's SLSQP with several starts on the
Table 5.2 pitch car (examples/vehicles/table-5-2-pitch.toml), comfort J1 over the four springs
and dampers, subject to RMS travel <= 12 mm at both axles and J2 <= 700 N.

Every function value comes from `ridehold eval --json` on a vehicle file with the trial values,
so the optimiser (SLSQP, finite-difference gradients) is independent of ridehold's augmented
Lagrangian and adjoint gradients. Run from the repository root after `cargo build --release`:

    python3 crates/ridehold-optim/tests/reference/slsqp_pitch.py
"""
import json
import re
import subprocess
import sys
import tempfile

import numpy as np
from scipy.optimize import minimize

BASE = open("examples/vehicles/table-5-2-pitch.toml").read()
NAMES = ["front.spring_stiffness", "front.damping", "rear.spring_stiffness", "rear.damping"]
SCALE = np.array([1e4, 1e3, 1e4, 1e3])
cache = {}


def evaluate(x):
    key = tuple(np.round(x, 12))
    if key in cache:
        return cache[key]
    values = x * SCALE
    text = BASE
    for section in ["front", "rear"]:
        k = values[0] if section == "front" else values[2]
        c = values[1] if section == "front" else values[3]
        block = re.search(r"\[%s\][^\[]*" % section, text).group(0)
        new = re.sub(r"spring_stiffness = [0-9.eE+-]+", "spring_stiffness = %.17g" % float(k), block)
        new = re.sub(r"\ndamping = [0-9.eE+-]+", "\ndamping = %.17g" % float(c), new)
        text = text.replace(block, new)
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
        f.write(text)
    out = subprocess.run(["target/release/ridehold", "eval", f.name, "--json"],
                         capture_output=True, text=True)
    if out.returncode != 0:
        cache[key] = None
        return None
    r = json.loads(out.stdout)
    travel = {w["wheel"]: w["suspension_deflection_rms"] for w in r["wheels"]}
    cache[key] = (r["j1"], r["j2"], travel["front"], travel["rear"])
    return cache[key]


def j1(x):
    r = evaluate(x)
    return 1e3 if r is None else r[0]


cons = [
    {"type": "ineq", "fun": lambda x: 1.0 - evaluate(x)[2] / 0.012},
    {"type": "ineq", "fun": lambda x: 1.0 - evaluate(x)[3] / 0.012},
    {"type": "ineq", "fun": lambda x: 1.0 - evaluate(x)[1] / 700.0},
]
bounds = [(0.01, 5.0), (0.05, 5.0), (0.01, 5.0), (0.05, 5.0)]
best = None
for start in [[0.85, 1.44, 1.49, 2.12], [0.3, 0.6, 0.3, 0.9], [0.1, 0.5, 0.2, 0.8],
              [1.5, 2.0, 1.5, 2.0], [0.05, 0.7, 0.25, 0.8]]:
    res = minimize(j1, np.array(start), method="SLSQP", bounds=bounds, constraints=cons,
                   options={"ftol": 1e-12, "maxiter": 500, "eps": 1e-7})
    r = evaluate(res.x)
    feasible = r is not None and r[1] <= 700.0 * (1 + 1e-6) and max(r[2], r[3]) <= 0.012 * (1 + 1e-6)
    print("start", start, "->", res.x * SCALE, "J1", res.fun, "feasible", feasible, res.message,
          file=sys.stderr)
    if feasible and (best is None or res.fun < best[0]):
        best = (res.fun, res.x * SCALE)
print("best J1 = %.9f at %s" % (best[0], best[1]))
