"""Python input at the edges (issue 35): every bad input is a ValueError naming the keyword
argument and the reason, never an OverflowError, a TypeError with an internal type name, or a
silently wrong number."""

import os

import numpy as np
import pytest

import ridehold

VEHICLES = os.path.join(os.path.dirname(__file__), "..", "..", "..", "examples", "vehicles")
PITCH = os.path.join(VEHICLES, "table-5-2-pitch.toml")
QCM = os.path.join(VEHICLES, "qcm-section-3-5.toml")
FULL = os.path.join(VEHICLES, "full-car.toml")


def test_a_name_given_twice_is_refused():
    qcm = ridehold.Vehicle.from_toml(QCM)
    pitch = ridehold.Vehicle.from_toml(PITCH)
    with pytest.raises(ValueError, match=r'^parameters: "front.damping" is given more than once'):
        pitch.evaluator(["front.damping", "rear.damping", "front.damping"])
    with pytest.raises(ValueError, match=r'^vary: "damping" is given more than once'):
        qcm.optimise("comfort", vary=["damping", "damping"])
    with pytest.raises(ValueError, match=r'^vary: "damping" is given more than once'):
        qcm.sweep("comfort", [20.0, 21.0], vary=["damping", "damping"])
    with pytest.raises(ValueError, match=r'^constraints: "j2" is given more than once'):
        qcm.optimise("comfort", constraints=["j2<=900", "j2<=800"])


def test_an_evaluator_needs_a_parameter_and_a_sane_thread_count():
    car = ridehold.Vehicle.from_toml(PITCH)
    with pytest.raises(ValueError, match="^parameters: "):
        car.evaluator([])
    for threads in (0, 5000):
        with pytest.raises(ValueError, match="^threads: "):
            car.evaluator(["front.damping"], threads=threads)


def test_numbers_out_of_range_are_value_errors_naming_the_keyword():
    car = ridehold.Vehicle.from_toml(PITCH)
    huge = 10**400
    with pytest.raises(ValueError, match="^speed: .*beyond double precision"):
        car.with_road(speed=huge)
    with pytest.raises(ValueError, match="^front.damping: .*beyond double precision"):
        car.with_parameters({"front.damping": huge})
    with pytest.raises(ValueError, match=r'^bounds\["front.damping"\] max: '):
        car.optimise("comfort", bounds={"front.damping": (None, huge)})
    with pytest.raises(ValueError, match=r"^speeds\[1\]: "):
        car.sweep("comfort", [20.0, huge])
    for seed in (-1, 2**64, huge):
        with pytest.raises(ValueError, match="^seed: must be a whole number from 0 to"):
            car.simulate(duration=60.0, seed=seed)
        with pytest.raises(ValueError, match="^seed: "):
            ridehold.road_profile(10.0, 0.1, road="B", seed=seed)
    with pytest.raises(ValueError, match="^threads: "):
        car.evaluator(["front.damping"], threads=-1)
    with pytest.raises(ValueError, match="^points: "):
        car.pareto(points=-3)


def test_a_bool_is_not_a_number():
    car = ridehold.Vehicle.from_toml(PITCH)
    with pytest.raises(TypeError, match="^speed: expected a number, got a bool"):
        car.with_road(speed=True)
    with pytest.raises(TypeError, match="^front.damping: expected a number, got a bool"):
        car.with_parameters({"front.damping": np.bool_(True)})
    with pytest.raises(TypeError, match="^threads: expected a whole number"):
        car.evaluator(["front.damping"], threads=True)
    with pytest.raises(TypeError, match="^seed: expected a whole number"):
        car.simulate(seed=1.5)
    # numpy numbers are numbers
    assert car.with_road(speed=np.float32(20.0)).speed == 20.0
    assert car.with_parameters({"front.damping": np.int64(1500)}).parameters()["front.damping"] == 1500.0


def test_the_road_is_refused_where_the_file_format_refuses_it():
    car = ridehold.Vehicle.from_toml(PITCH)
    qcm = ridehold.Vehicle.from_toml(QCM)
    with pytest.raises(ValueError, match="^road: give either road .* or gd_n0, not both"):
        car.with_road(road="B", gd_n0=1e-6)
    with pytest.raises(ValueError, match="^road: give either road .* or gd_n0, not both"):
        ridehold.road_profile(10.0, 0.1, road="B", gd_n0=1e-6)
    with pytest.raises(ValueError, match="^correlation: the quarter-car model has no two wheels in one track"):
        qcm.with_road(correlation="delayed")
    with pytest.raises(ValueError, match='^correlation: unknown correlation "uncorrelated"'):
        car.with_road(correlation="uncorrelated")
    assert car.with_road(correlation="in-phase").evaluate()["j1"] > 0.0


def test_evaluate_takes_any_array_like_and_names_the_shape_it_needs():
    car = ridehold.Vehicle.from_toml(PITCH)
    ev = car.evaluator(["front.damping", "rear.damping"], threads=1)
    rows = [[1400, 2100], [1500.0, 2000.0]]
    expected = ev.evaluate(np.array(rows, dtype=np.float64))
    assert np.array_equal(ev.evaluate(rows), expected)
    assert np.array_equal(ev.evaluate(np.array(rows, dtype=np.int32)), expected)
    assert np.array_equal(ev.evaluate(np.asfortranarray(np.array(rows, dtype=np.float64))), expected)
    # a 1-D design is one row (test_an_evaluator_takes_1d_arrays_and_lists)
    for bad in (np.zeros((2, 2, 2)), [["a", "b"]], "rows"):
        with pytest.raises(ValueError, match=r"^values: expected a 2-D float64 array of shape \(N, 2\)"):
            ev.evaluate(bad)


def test_a_simulation_shorter_than_its_slowest_mode_is_refused():
    car = ridehold.Vehicle.from_toml(PITCH)
    for duration in (1e-4, 2.0, 0.0, -5.0, float("nan")):
        with pytest.raises(ValueError, match="^duration: "):
            car.simulate(duration=duration)


def test_messages_name_the_range_and_print_short_numbers():
    car = ridehold.Vehicle.from_toml(PITCH)
    with pytest.raises(ValueError, match=r"^waviness: must be in \(1, 5\).*, got 5$"):
        car.with_road(waviness=5.0)
    with pytest.raises(ValueError, match=r"^cutoff: must be finite and >= 0.*, got -1e-300$"):
        car.with_road(cutoff=-1e-300)
    for call in (
        lambda: car.with_road(speed=-1e-300),
        lambda: car.with_parameters({"front.damping": -1e-300}),
        lambda: car.evaluator(["front.damping"]).evaluate([[-1e-300]]),
        lambda: car.simulate(duration=1e-300),
        lambda: car.optimise("comfort", constraints=["j2<=1e-300"]),
    ):
        with pytest.raises((ValueError, ridehold.Error)) as e:
            call()
        message = str(e.value)
        assert "1e-300" in message and len(message) < 300, message
    assert "1e300 m/s" in repr(car.with_road(speed=1e300))


# Each runs for 7 s or more uninterrupted on the reference machine (the shaped full car's
# spectral route takes about 0.1 s per design on one thread, an optimisation on it about 7 s;
# the simulation is 3800 s of the full car, 7 s): longer than the 3 s the test waits after
# the signal, which is itself three times the second the interrupt is allowed. A call that
# ran to its end would be interrupted only after it returned, so the wait is the test.
LONG_WORK = {
    "evaluate": (
        "car = ridehold.Vehicle.from_toml(FULL).with_road(waviness=2.5)\n"
        "ev = car.evaluator(['front.damping', 'rear.damping'], weighted=True, threads=1)\n"
        "ready()\n"
        "ev.evaluate(np.tile([[1500.0, 1500.0]], (2000, 1)))"
    ),
    "optimise": (
        "car = ridehold.Vehicle.from_toml(FULL).with_road(waviness=2.5)\n"
        "ready()\n"
        "car.optimise('road-holding')"
    ),
    "sweep": (
        "car = ridehold.Vehicle.from_toml(FULL).with_road(waviness=2.5)\n"
        "ready()\n"
        "car.sweep('road-holding', np.linspace(10.0, 40.0, 2000))"
    ),
    "simulate": (
        "car = ridehold.Vehicle.from_toml(FULL)\n"
        "ready()\n"
        "car.simulate(duration=3800.0)"
    ),
}


@pytest.mark.parametrize("call", sorted(LONG_WORK))
def test_ctrl_c_interrupts_long_work(call):
    """SIGINT (Ctrl-C) during a long call raises KeyboardInterrupt from inside it, within a
    second: the process ends within 3 s of the signal, before the work would have."""
    import signal
    import subprocess
    import sys
    import time

    code = (
        "import sys, numpy as np, ridehold\n"
        f"FULL = {FULL!r}\n"
        "def ready():\n"
        "    print('ready', flush=True)\n"
        f"{LONG_WORK[call]}\n"
        "print('done', flush=True)\n"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    assert child.stdout.readline().strip() == "ready", child.stderr.read()
    time.sleep(0.5)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    try:
        out, err = child.communicate(timeout=3.0)
    except subprocess.TimeoutExpired:
        child.kill()
        child.communicate()
        pytest.fail(f"{call} was still running 3 s after SIGINT")
    waited = time.monotonic() - sent
    assert "done" not in out, f"{call} ran to its end ({waited:.1f} s after the signal)"
    assert "KeyboardInterrupt" in err, err
    assert child.returncode != 0


def test_an_implausible_spring_is_a_warning_not_an_error():
    import warnings
    d = {"model": "quarter-car", "sprung_mass": 250.0, "unsprung_mass": 35.0,
         "tyre_stiffness": 150000.0, "spring_stiffness": 16.0, "damping": 1200.0,
         "road": {"class": "C", "speed": 25.0}}
    with pytest.warns(UserWarning, match="spring stiffness in N/m"):
        car = ridehold.Vehicle.from_dict(d)
    assert car.evaluate()["j1"] > 0.0
    with pytest.warns(UserWarning, match="damping in N s/m"):
        car.with_parameters({"spring_stiffness": 16000.0, "damping": 1.2})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        car.with_parameters({"spring_stiffness": 16000.0})


def test_an_evaluator_takes_1d_arrays_and_lists():
    car = ridehold.Vehicle.from_toml(os.path.join(VEHICLES, "table-5-2-pitch.toml"))
    one = car.evaluator(["front.damping"])
    column = one.evaluate(np.array([1200.0, 1500.0, 1800.0]))
    assert column.shape == (3, 2)
    np.testing.assert_array_equal(column, one.evaluate([[1200.0], [1500.0], [1800.0]]))
    two = car.evaluator(["front.damping", "rear.damping"])
    row = two.evaluate([1500.0, 2000.0])
    assert row.shape == (1, 2)
    np.testing.assert_array_equal(row, two.evaluate(np.array([[1500.0, 2000.0]])))
    with pytest.raises(ValueError, match="^values: .*got 3 values"):
        two.evaluate([1.0, 2.0, 3.0])
