"""The Python package against the command line: the same numbers (to 1e-12), the same
errors, the vectorised evaluator against `ridehold grid`, and a small Dask study.

The binary is `RIDEHOLD_BIN` (CI sets it to the one `cargo test` built) or `ridehold` on PATH.
"""

import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import ridehold

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
VEHICLES = os.path.join(ROOT, "examples", "vehicles")
FILES = sorted(os.path.join(VEHICLES, f) for f in os.listdir(VEHICLES) if f.endswith(".toml"))
PITCH = os.path.join(VEHICLES, "table-5-2-pitch.toml")
FULL = os.path.join(VEHICLES, "full-car.toml")


def binary():
    b = os.environ.get("RIDEHOLD_BIN") or shutil.which("ridehold")
    if not b:
        pytest.fail("set RIDEHOLD_BIN to the ridehold binary (cargo build -p ridehold-cli)")
    return b


def cli(*args):
    out = subprocess.run([binary(), *args], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def cli_error(*args):
    out = subprocess.run([binary(), *args], capture_output=True, text=True)
    assert out.returncode != 0
    return out.stderr.strip().removeprefix("error: ")


def same(a, b, tol=1e-12, path=""):
    """Equal structures; numbers to `tol` relative."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{path}: {a.keys()} vs {b.keys()}"
        for k in a:
            same(a[k], b[k], tol, f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, tol, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert math.isclose(a, b, rel_tol=tol, abs_tol=0.0) or a == b, f"{path}: {a} vs {b}"
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"


@pytest.mark.parametrize("path", FILES, ids=os.path.basename)
def test_evaluate_equals_the_cli(path):
    same(ridehold.Vehicle.from_toml(path).evaluate(), cli("eval", path, "--json"))


@pytest.mark.parametrize("path", FILES, ids=os.path.basename)
def test_modes_equal_the_cli(path):
    modes = ridehold.Vehicle.from_toml(path).modes()
    same(modes, cli("modes", path, "--json"))
    assert modes["modes"][0]["frequency"] > 0.0 and modes["static"]["corners"]


def test_spectrum_equals_the_cli_and_names_its_keywords():
    car = ridehold.Vehicle.from_toml(FULL)
    same(car.spectrum(points=50), cli("spectrum", FULL, "--points", "50", "--json"))
    with pytest.raises(ValueError, match="^f_max: "):
        car.spectrum(f_min=2.0, f_max=1.0)
    with pytest.raises(ValueError, match="^points"):
        car.spectrum(points=1)


def test_a_sweep_keeps_the_speeds_it_solved():
    car = ridehold.Vehicle.from_toml(PITCH)
    limits = ["j1<=0.3", "suspension_deflection.front<=0.005", "suspension_deflection.rear<=0.005"]
    points = car.sweep("road-holding", [10.0, 20.0], constraints=limits)
    assert [p["status"] for p in points] == ["converged", "failed"]
    assert "j1 <= 0.3" in points[1]["reason"]
    flags = [a for c in limits for a in ("--constraint", c)]
    swept = cli("sweep", PITCH, "--objective", "road-holding", "--speeds", "10:20:10", "--json", *flags)
    same(points[0], swept[0])
    assert swept[1]["status"] == "failed" and swept[1]["reason"].startswith("--constraint: ")
    assert points[1]["reason"].startswith("constraints: ")
    with pytest.raises(ridehold.Error, match="no optimum at any speed"):
        car.sweep("road-holding", [20.0, 30.0], constraints=limits)


def test_report_writes_the_cli_report(tmp_path):
    page = tmp_path / "report.html"
    ridehold.Vehicle.from_toml(PITCH).report(str(page))
    cli_page = tmp_path / "cli.html"
    out = subprocess.run([binary(), "report", PITCH, "-o", str(cli_page)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert page.read_text() == cli_page.read_text()
    with pytest.raises(ValueError, match="^path: cannot write"):
        ridehold.Vehicle.from_toml(PITCH).report(str(tmp_path / "missing" / "r.html"))


def test_optimise_sweep_pareto_grid_simulate_equal_the_cli():
    car = ridehold.Vehicle.from_toml(PITCH)
    same(car.optimise("road-holding"), cli("optimise", PITCH, "--objective", "road-holding", "--json"))
    same(
        car.optimise(
            "comfort",
            vary=["front.damping", "rear.damping"],
            bounds={"rear.damping": (None, 1500.0)},
            constraints=["suspension_deflection.front<=0.012"],
        ),
        cli(
            "optimise", PITCH, "--objective", "comfort", "--vary", "front.damping,rear.damping",
            "--max", "rear.damping=1500", "--constraint", "suspension_deflection.front<=0.012",
            "--json",
        ),
    )
    same(
        car.sweep("comfort", speeds=np.array([10.0, 20.0, 30.0])),
        cli("sweep", PITCH, "--objective", "comfort", "--speeds", "10:30:10", "--json"),
    )
    same(car.pareto(points=3), cli("pareto", PITCH, "--points", "3", "--json"))
    same(
        car.grid("road-holding", x=("front.damping", [1000.0, 1500.0]), y=("rear.damping", [1800.0, 2400.0])),
        cli("grid", PITCH, "--objective", "road-holding", "--x", "front.damping=1000:1500:2",
            "--y", "rear.damping=1800:2400:2", "--json"),
    )
    same(car.simulate(duration=60.0, seed=3), cli("simulate", PITCH, "--duration", "60", "--seed", "3", "--json"))
    same(
        car.simulate(duration=60.0, seed=3, runs=3),
        cli("simulate", PITCH, "--duration", "60", "--seed", "3", "--seeds", "3", "--json"),
    )


def test_repeated_drives_give_the_mean_and_its_standard_error():
    """Three drives: the mean of the three single drives' values, its standard error their
    sample standard deviation over sqrt(3), and the covariance within the stated agreement."""
    car = ridehold.Vehicle.from_toml(PITCH)
    study = car.simulate(duration=120.0, seed=5, runs=3)
    assert study["runs"] == 3 and study["standard_errors"] == "spread of the runs"
    singles = [car.simulate(duration=120.0, seed=5 + 16 * r)["j1"]["simulated"] for r in range(3)]
    mean = sum(singles) / 3
    sd = (sum((x - mean) ** 2 for x in singles) / 2) ** 0.5
    assert abs(study["j1"]["simulated"] / mean - 1) < 1e-12
    assert abs(study["j1"]["standard_error"] / (sd / 3 ** 0.5) - 1) < 1e-9
    z = study["j1"]["standard_score"]
    assert z == pytest.approx((study["j1"]["simulated"] - study["j1"]["covariance"]) / study["j1"]["standard_error"])
    with pytest.raises(ValueError, match="^runs: must be a whole number from 1"):
        car.simulate(runs=0)


def test_full_car_through_python():
    car = ridehold.Vehicle.from_toml(FULL)
    assert car.model == "full-car"
    r = car.evaluate()
    assert [w["wheel"] for w in r["wheels"]] == ["front_left", "front_right", "rear_left", "rear_right"]
    o = car.optimise("road-holding", vary=["front.anti_roll_bar_stiffness", "rear.anti_roll_bar_stiffness"])
    assert o["converged"] and o["j"] <= r["j2"]


def test_coherent_tracks_equal_the_cli(tmp_path):
    car = ridehold.Vehicle.from_toml(FULL)
    iso = car.with_road(coherence="isotropic")
    text = open(FULL).read().replace("[road]", '[road]\ncoherence = "isotropic"', 1)
    path = tmp_path / "iso.toml"
    path.write_text(text)
    same(iso.evaluate(), cli("eval", str(path), "--json"))
    assert iso.evaluate()["road"]["coherence"] == "isotropic"
    assert iso.evaluate()["lateral_acceleration_rms"] < 0.9 * car.evaluate()["lateral_acceleration_rms"]
    rational = car.with_road(coherence="rational", coherence_corner=0.05)
    assert rational.evaluate()["road"]["coherence_corner"] == 0.05
    # the corner alone moves a rational coherence, and is refused on any other
    assert rational.with_road(coherence_corner=0.1).evaluate()["road"]["coherence_corner"] == 0.1
    with pytest.raises(ValueError, match="^coherence_corner: applies to coherence"):
        car.with_road(coherence_corner=0.05)
    with pytest.raises(ValueError, match="^coherence_corner: missing key"):
        car.with_road(coherence="rational")
    with pytest.raises(ValueError, match="^coherence: a coherence between left and right tracks"):
        ridehold.Vehicle.from_toml(PITCH).with_road(coherence="isotropic")
    with pytest.raises(ValueError, match="^coherence: unknown coherence"):
        car.with_road(coherence="lateral")


CASES = """
[[case]]
name = "driver"
weight = 0.6

[[case]]
name = "laden"
weight = 0.4
class = "C"
speed = 20.0
masses = [{ mass = 150.0, x = -0.55, z = 0.15 }, { mass = 60.0, x = -1.9, z = 0.0 }]
"""


def test_load_cases_equal_the_cli(tmp_path):
    path = tmp_path / "cases.toml"
    path.write_text(open(FULL).read() + CASES)
    car = ridehold.Vehicle.from_toml(str(path))
    same(car.evaluate(), cli("eval", str(path), "--json"))
    assert [c["name"] for c in car.evaluate()["cases"]] == ["driver", "laden"]
    # the same cases given as dicts
    dicts = [
        {"name": "driver", "weight": 0.6},
        {
            "name": "laden",
            "weight": 0.4,
            "class": "C",
            "speed": 20.0,
            "masses": [{"mass": 150.0, "x": -0.55, "z": 0.15}, {"mass": 60.0, "x": -1.9, "z": 0.0}],
        },
    ]
    same(ridehold.Vehicle.from_toml(FULL).with_cases(dicts).evaluate(), car.evaluate())
    for how in ["mean", "worst"]:
        same(
            car.optimise("comfort", cases=how),
            cli("optimise", str(path), "--objective", "comfort", "--cases", how, "--json"),
        )
    dampers = ["front.damping", "rear.damping"]
    same(
        car.pareto(points=3, vary=dampers, cases="worst"),
        cli("pareto", str(path), "--points", "3", "--vary", ",".join(dampers), "--cases", "worst", "--json"),
    )
    with pytest.raises(ValueError, match="^cases: the file has no load cases"):
        ridehold.Vehicle.from_toml(FULL).optimise("comfort", cases="mean")
    with pytest.raises(ValueError, match="^cases: the file has no load cases"):
        ridehold.Vehicle.from_toml(FULL).pareto(points=3, cases="mean")
    with pytest.raises(ValueError, match="^case a: weight: must be a positive"):
        ridehold.Vehicle.from_toml(FULL).with_cases([{"name": "a", "weight": 0}])
    with pytest.raises(TypeError, match="^cases\\[0\\]: expected a dict"):
        ridehold.Vehicle.from_toml(FULL).with_cases([3])


def test_tolerance_equals_the_cli(tmp_path):
    path = tmp_path / "tol.toml"
    path.write_text(open(PITCH).read() + '\n[tolerance]\n"front.damping" = 0.1\n"rear.damping" = 0.1\n')
    car = ridehold.Vehicle.from_toml(str(path))
    limit = "suspension_deflection.front<=0.0058"
    cli_t = cli("eval", str(path), "--tolerance", "--samples", "500", "--seed", "4", "--constraint", limit, "--json")
    same(car.tolerance(samples=500, seed=4, constraints=[limit]), cli_t["tolerance"])
    # a dict in place of the file's table
    plain = ridehold.Vehicle.from_toml(PITCH)
    same(plain.tolerance({"front.damping": 0.1, "rear.damping": 0.1}, samples=500, seed=4, constraints=[limit]), cli_t["tolerance"])
    with pytest.raises(ValueError, match="^front.damping: a relative tolerance must be above 0"):
        plain.tolerance({"front.damping": 1.5})
    with pytest.raises(ValueError, match="^samples: must be a whole number from 1 to 1000000"):
        car.tolerance(samples=0)
    with pytest.raises(TypeError, match="^seed: expected a whole number"):
        car.tolerance(seed=1.5)


def test_from_dict_equals_the_file():
    import tomllib

    with open(PITCH, "rb") as f:
        d = tomllib.load(f)
    same(ridehold.Vehicle.from_dict(d).evaluate(), ridehold.Vehicle.from_toml(PITCH).evaluate())
    car = ridehold.Vehicle.from_toml(PITCH).with_parameters({"front.damping": 1500.0})
    assert car.parameters()["front.damping"] == 1500.0
    faster = car.with_road(speed=30.0, road="C")
    assert faster.speed == 30.0 and faster.evaluate()["road"]["class"] == "C"


def test_vectorised_evaluator_equals_grid():
    car = ridehold.Vehicle.from_toml(PITCH)
    xs, ys = np.linspace(800.0, 2000.0, 7), np.linspace(1200.0, 3000.0, 5)
    g1 = cli("grid", PITCH, "--objective", "comfort", "--x", "front.damping=800:2000:7",
             "--y", "rear.damping=1200:3000:5", "--json")
    g2 = cli("grid", PITCH, "--objective", "road-holding", "--x", "front.damping=800:2000:7",
             "--y", "rear.damping=1200:3000:5", "--json")
    # the grid's layout: j[iy * len(x) + ix]
    rows = np.array([[x, y] for y in ys for x in xs])
    for threads in (None, 1, 2):
        j = car.evaluator(["front.damping", "rear.damping"], threads=threads).evaluate(rows)
        assert j.shape == (len(rows), 2)
        np.testing.assert_allclose(j[:, 0], g1["j"], rtol=1e-12, atol=0)
        np.testing.assert_allclose(j[:, 1], g2["j"], rtol=1e-12, atol=0)


def test_an_evaluator_gives_any_constrainable_output_as_a_column():
    car = ridehold.Vehicle.from_toml(FULL)
    names = ["suspension_deflection.front_left", "tyre_load_ratio.rear_right", "tyre_load.rear_left"]
    ev = car.evaluator(["front.damping", "rear.damping"], outputs=names, weighted=True)
    assert ev.columns == ["j1", "j2", "iso2631", *names]
    rows = [[1500.0, 1100.0], [2000.0, 1400.0], [1730.0, 1280.0]]
    table = ev.evaluate(rows)
    assert table.shape == (3, 6)
    # each row is what eval prints for that design, to the covariance's rounding
    for row, values in zip(rows, table):
        one = car.with_parameters({"front.damping": row[0], "rear.damping": row[1]}).evaluate()
        wheels = {w["wheel"]: w for w in one["wheels"]}
        expected = [one["j1"], one["j2"], one["iso2631"]["total"],
                    wheels["front_left"]["suspension_deflection_rms"],
                    wheels["rear_right"]["tyre_load_ratio"], wheels["rear_left"]["tyre_load_rms"]]
        np.testing.assert_allclose(values, expected, rtol=1e-10, atol=0)
    # a travel limit filters designs
    assert (table[:, 3] <= 0.006).sum() >= 1
    with pytest.raises(ValueError, match="^outputs: unknown output"):
        car.evaluator(["front.damping"], outputs=["travel.front_left"])
    with pytest.raises(ValueError, match="more than once"):
        car.evaluator(["front.damping"], outputs=["j1", "j1"])


def test_errors_carry_the_cli_messages():
    missing = os.path.join(VEHICLES, "no-such-car.toml")
    with pytest.raises(ValueError) as e:
        ridehold.Vehicle.from_toml(missing)
    assert str(e.value) == cli_error("eval", missing)
    car = ridehold.Vehicle.from_toml(PITCH)
    with pytest.raises(ValueError, match="unknown parameter"):
        car.with_parameters({"middle.damping": 1.0})
    with pytest.raises(ValueError, match="front.damping"):
        car.with_parameters({"front.damping": -1.0})
    with pytest.raises(ValueError, match="not a design parameter"):
        car.evaluator(["sprung_mass"])
    with pytest.raises(ValueError, match="columns"):
        car.evaluator(["front.damping"]).evaluate(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="objective"):
        car.optimise("speed")
    with pytest.raises(ValueError, match="model"):
        ridehold.Vehicle.from_dict({"model": "bicycle", "road": {"class": "B", "speed": 25.0}})
    # numerical refusals are ridehold.Error subclasses, with the CLI's message
    unequal = ridehold.Vehicle.from_toml(FULL).with_parameters({"rear.half_track": 0.7})
    with pytest.raises(ridehold.NumericalError, match="no stationary variance"):
        unequal.evaluate()
    assert issubclass(ridehold.NumericalError, ridehold.Error)
    with pytest.raises(ridehold.NumericalError, match="row 1"):
        car.evaluator(["front.damping"]).evaluate(np.array([[1400.0], [1e15]]))
    with pytest.raises(ridehold.Error, match="cannot be met"):
        car.optimise("comfort", constraints=["j2<=1"])


def test_dask_study_on_a_two_worker_local_cluster():
    distributed = pytest.importorskip("distributed", reason="pip install ridehold[dask]")
    sys.path.insert(0, os.path.join(ROOT, "examples", "python"))
    import dask_study

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster:
        with distributed.Client(cluster) as client:
            best = dask_study.study(client, path=PITCH, count=9 * 2000, block=1000)
    assert len(best) == 9
    # every case's best design, evaluated again in this process, gives the same J2
    for (road, speed), (j2, x) in best.items():
        car = ridehold.Vehicle.from_toml(PITCH).with_road(speed=speed, road=road)
        again = car.evaluator(dask_study.PARAMETERS).evaluate(x[None, :])[0, 1]
        assert math.isclose(again, j2, rel_tol=1e-12)
    # J2 scales with sqrt(Gd(n0) V): class B is twice class A at the same speed
    assert best[("B", 25.0)][0] > best[("A", 25.0)][0]


def test_dask_tolerance_study_agrees_with_the_library():
    distributed = pytest.importorskip("distributed", reason="pip install ridehold[dask]")
    sys.path.insert(0, os.path.join(ROOT, "examples", "python"))
    import dask_tolerance

    path = os.path.join(ROOT, "examples", "studies", "full-car-duty-cycle.toml")
    n = 4000
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster:
        with distributed.Client(cluster) as client:
            rows = dask_tolerance.study(client, path=path, count=n, block=1000)
    assert rows.shape == (n, 4)
    stats, share = dask_tolerance.summary(rows, 0.0055)
    # the library's own Monte Carlo of the same bands, another stream: the means agree within
    # four standard errors of their difference
    t = ridehold.Vehicle.from_toml(path).tolerance(samples=n, seed=9)
    for name in ["j1", "j2", "iso2631"]:
        mean, std, _ = stats[name]
        se = math.sqrt(std**2 / n + t[name]["std"] ** 2 / n)
        assert abs(mean - t[name]["mean"]) < 4 * se, (name, mean, t[name]["mean"], se)
    assert 0.0 < share < 1.0


def test_road_profile_equals_the_cli():
    out = subprocess.run(
        [binary(), "road", "--class", "C", "--length", "200", "--dx", "0.5", "--seed", "4"],
        capture_output=True, text=True, check=True,
    )
    heights = np.array([float(line.split(",")[1]) for line in out.stdout.splitlines()[1:]])
    r = ridehold.road_profile(200.0, 0.5, road="C", seed=4)
    assert r.shape == heights.shape
    # the CLI prints 9 significant digits
    np.testing.assert_allclose(r, heights, rtol=1e-8, atol=1e-12)
    with pytest.raises(ValueError, match="road"):
        ridehold.road_profile(200.0, 0.5, road="Z")


def test_numpy_integer_speeds_and_rows():
    car = ridehold.Vehicle.from_toml(PITCH)
    s = car.sweep("comfort", speeds=np.arange(10, 13))
    assert [p["speed"] for p in s] == [10.0, 11.0, 12.0]
    j = car.evaluator(["front.damping"]).evaluate(np.array([[1400.0]]))
    assert j.shape == (1, 2)


def test_shaped_roads_and_the_iso_objective_equal_the_cli(tmp_path):
    """A road with a cut-off (the [road] keys or with_road), the comfort-iso2631 objective and
    the ISO front: the same numbers as the command line."""
    text = open(PITCH).read().replace("[road]", "[road]\ncutoff = 0.011\nwaviness = 2.0", 1)
    shaped = tmp_path / "shaped.toml"
    shaped.write_text(text)
    car = ridehold.Vehicle.from_toml(PITCH).with_road(cutoff=0.011)
    same(car.evaluate(), cli("eval", str(shaped), "--json"))
    assert car.evaluate()["road"]["cutoff"] == 0.011
    same(car.optimise("comfort-iso2631"), cli("optimise", str(shaped), "--objective", "comfort-iso2631", "--json"))
    same(
        car.pareto(points=3, comfort="comfort-iso2631"),
        cli("pareto", str(shaped), "--points", "3", "--comfort", "comfort-iso2631", "--json"),
    )
    # the vectorised evaluator on the shaped road equals grid
    ev = car.evaluator(["front.damping", "rear.damping"])
    rows = np.array([[1000.0, 1800.0], [1500.0, 1800.0], [1000.0, 2400.0], [1500.0, 2400.0]])
    grid = cli("grid", str(shaped), "--objective", "road-holding", "--x", "front.damping=1000:1500:2",
               "--y", "rear.damping=1800:2400:2", "--json")
    assert np.allclose(ev.evaluate(rows)[:, 1], grid["j"], rtol=1e-12, atol=0.0)
    # weighted: a third column, the ISO total of `grid --objective comfort-iso2631`
    iso = cli("grid", str(shaped), "--objective", "comfort-iso2631", "--x", "front.damping=1000:1500:2",
              "--y", "rear.damping=1800:2400:2", "--json")
    out = car.evaluator(["front.damping", "rear.damping"], weighted=True).evaluate(rows)
    assert out.shape == (4, 3)
    assert np.allclose(out[:, 2], iso["j"], rtol=1e-12, atol=0.0)
    white = ridehold.Vehicle.from_toml(PITCH)
    iso_white = cli("grid", PITCH, "--objective", "comfort-iso2631", "--x", "front.damping=1000:1500:2",
                    "--y", "rear.damping=1800:2400:2", "--json")
    out = white.evaluator(["front.damping", "rear.damping"], weighted=True, threads=1).evaluate(rows)
    assert np.allclose(out[:, 2], iso_white["j"], rtol=1e-12, atol=0.0)
    wavy = ridehold.Vehicle.from_toml(PITCH).with_road(waviness=2.5)
    assert wavy.evaluate()["j2"] < ridehold.Vehicle.from_toml(PITCH).evaluate()["j2"]
    assert wavy.optimise("road-holding", vary=["front.damping", "rear.damping"])["converged"]
    with pytest.raises(ValueError, match="waviness"):
        car.with_road(waviness=7.0)
    a = ridehold.road_profile(100.0, 0.1, road="B", waviness=3.0, cutoff=0.01)
    out = subprocess.run(
        [binary(), "road", "--class", "B", "--length", "100", "--dx", "0.1", "--waviness", "3", "--cutoff", "0.01"],
        capture_output=True, text=True,
    )
    assert out.returncode == 0, out.stderr
    heights = np.array([float(l.split(",")[1]) for l in out.stdout.splitlines()[1:]])
    assert np.allclose(a, heights, rtol=1e-8, atol=1e-14)


def test_road_fit_equals_the_cli(tmp_path):
    """A profile written from road_profile (5 km of class C at 5 cm, two tracks): road_fit's
    dict equals ``ridehold road-fit --json``, finds class C, and a bad file is a ValueError
    naming the row and the column."""
    left = ridehold.road_profile(5000.0, 0.05, road="C", seed=3)
    right = ridehold.road_profile(5000.0, 0.05, road="C", seed=4)
    path = tmp_path / "measured.csv"
    with open(path, "w") as f:
        f.write("x,z_left,z_right\n")
        for j, (a, b) in enumerate(zip(left, right)):
            f.write(f"{j * 0.05!r},{float(a)!r},{float(b)!r}\n")
    fit = ridehold.road_fit(str(path))
    same(fit, cli("road-fit", str(path), "--json"))
    assert [t["class"] for t in fit["tracks"]] == ["C", "C"]
    assert len(fit["coherence"]) >= 20
    assert "fitted_cutoff" not in fit["tracks"][0]
    cut = ridehold.road_fit(str(path), cutoff=True)
    same(cut, cli("road-fit", str(path), "--cutoff", "--json"))
    assert cut["tracks"][0]["fitted_cutoff"]["cutoff"]["interval"][0] < 0.011
    bad = tmp_path / "bad.csv"
    bad.write_text("x,z\n0,1\n0.05,oops\n")
    with pytest.raises(ValueError, match=r"row 3, column 2 \(z\): not a number"):
        ridehold.road_fit(str(bad))


def test_a_drive_over_a_measured_profile_equals_the_cli(tmp_path):
    """simulate(profile=...) is ``ridehold simulate --profile --json``; a profile with the
    wrong number of tracks for the model, or a duration beside it, is a ValueError."""
    heights = ridehold.road_profile(8000.0, 0.05, road="B", seed=6)
    path = tmp_path / "measured.csv"
    with open(path, "w") as f:
        f.write("x,z\n")
        for j, h in enumerate(heights):
            f.write(f"{j * 0.05!r},{float(h)!r}\n")
    car = ridehold.Vehicle.from_toml(PITCH)
    drive = car.simulate(profile=str(path))
    same(drive, cli("simulate", PITCH, "--profile", str(path), "--json"))
    assert drive["agrees"] is None and drive["profile"] == str(path)
    with pytest.raises(ValueError, match="^profile: .*2 track"):
        ridehold.Vehicle.from_toml(FULL).simulate(profile=str(path))
    with pytest.raises(ValueError, match="^profile: the profile sets the duration"):
        car.simulate(profile=str(path), duration=60.0)
