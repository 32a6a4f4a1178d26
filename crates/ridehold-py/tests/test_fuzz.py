"""The Python API fuzzed as the command line is (crates/ridehold-cli/tests/fuzz.rs): random
vehicles, roads and arguments, hostile numbers and types among them. Every call either returns
finite numbers or raises one of the documented exceptions with one line that names what is
wrong; never a crash, an OverflowError, a bare Rust type name, or a non-finite number.

The examples are drawn from a fixed seed (``derandomize``), so that a run does not depend on
the draw; ``RIDEHOLD_FUZZ_CASES`` sets how many (default 150).
"""

import math
import os

import numpy as np

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import ridehold

VEHICLES = os.path.join(os.path.dirname(__file__), "..", "..", "..", "examples", "vehicles")
FILES = sorted(os.path.join(VEHICLES, f) for f in os.listdir(VEHICLES) if f.endswith(".toml"))
CASES = int(os.environ.get("RIDEHOLD_FUZZ_CASES", "150"))

# the exceptions a bad input or an uncertifiable result may raise
DOCUMENTED = (ValueError, TypeError, ridehold.Error)
# names of Rust types, which a message must not show a Python user
RUST_TYPES = ("PyString", "PyAny", "PyReadonlyArray", "f64", "usize", "u64", "Vec<", "Option<")

# hostile numbers next to plausible ones: a finite answer or a refusal, never a crash
NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.sampled_from([0.0, -1.0, 1e-300, 1e300, 2.5, 25.0, 1500.0, 10**400, -(10**400), 2**64]),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.booleans(),
    st.just(None),
    st.just("25"),
)
WHOLE = st.one_of(
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0, 1, 2, 3, 11, 10**400]),
    st.floats(allow_nan=True, width=64),
    st.booleans(),
)
CLASSES = st.sampled_from(["A", "B", "C", "D", "H", "Z", "", "b"])


def finite(value, path="result"):
    """Every number in a result is finite (None stands for an optional value)."""
    if isinstance(value, dict):
        for k, v in value.items():
            finite(v, f"{path}.{k}")
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            finite(v, f"{path}[{i}]")
    elif isinstance(value, np.ndarray):
        assert np.all(np.isfinite(value)), f"{path}: {value}"
    elif isinstance(value, float):
        assert math.isfinite(value), f"{path}: {value}"


def outcome(call):
    """Runs `call`: a finite result, or a documented exception with a one-line message."""
    try:
        result = call()
    except DOCUMENTED as e:
        event(f"refused: {type(e).__name__}")
        message = str(e)
        assert message and "\n" not in message, repr(message)
        assert len(message) < 1000, message
        assert "panicked" not in message, message
        assert not any(t in message for t in RUST_TYPES), message
        return None
    event("returned")
    finite(result)
    return result


@st.composite
def vehicles(draw, wavy):
    """A bundled vehicle, perhaps on another road (of waviness other than 2 only when `wavy`)
    and with a parameter changed."""
    car = ridehold.Vehicle.from_toml(draw(st.sampled_from(FILES)))
    road = {}
    if draw(st.booleans()):
        road["speed"] = draw(NUMBERS)
    if draw(st.booleans()):
        road["road"] = draw(CLASSES)
    if draw(st.booleans()):
        road["gd_n0"] = draw(NUMBERS)
    if draw(st.booleans()):
        road["correlation"] = draw(st.sampled_from(["delayed", "in-phase", "uncorrelated", "x"]))
    if wavy and draw(st.integers(0, 3)) == 0:
        # w != 2 takes the spectral route (a tenth of a second per evaluation): drawn rarely,
        # and never for an optimisation (seconds each)
        road["waviness"] = draw(st.one_of(st.sampled_from([1.5, 2.5, 4.9, 5.0, 1.0]), NUMBERS))
    if draw(st.booleans()):
        road["cutoff"] = draw(st.one_of(st.sampled_from([0.0, 0.01, 1e-4]), NUMBERS))
    moved = outcome(lambda: car.with_road(**road))
    if moved is not None:
        car = moved
    if draw(st.booleans()):
        name = draw(st.sampled_from(sorted(car.parameters()) + ["no_such_parameter"]))
        moved = outcome(lambda: car.with_parameters({name: draw(NUMBERS)}))
        if moved is not None:
            car = moved
    return car


@settings(
    max_examples=CASES,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(data=st.data())
def test_random_calls_return_finite_numbers_or_name_what_is_wrong(data):
    action = data.draw(
        st.sampled_from(["evaluate", "evaluator", "optimise", "sweep", "simulate", "road", "grid"])
    )
    car = data.draw(vehicles(wavy=action not in ("optimise", "sweep")))
    design = car.design_parameters()
    names = data.draw(st.lists(st.sampled_from(design + ["sprung_mass"]), min_size=0, max_size=3))
    if action == "evaluate":
        outcome(car.evaluate)
    elif action == "evaluator":
        rows = data.draw(
            st.one_of(
                st.lists(st.lists(NUMBERS, min_size=len(names), max_size=len(names)), max_size=4),
                st.just("rows"),
                st.just(np.zeros((2, 2, 2))),
            )
        )
        threads = data.draw(st.one_of(st.none(), WHOLE))
        ev = outcome(lambda: car.evaluator(names, threads=threads, weighted=data.draw(st.booleans())))
        if ev is not None:
            out = outcome(lambda: ev.evaluate(rows))
            if out is not None:
                assert out.shape[0] == len(rows)
    elif action == "optimise":
        bounds = {}
        for n in names:
            bounds[n] = (data.draw(NUMBERS), data.draw(NUMBERS))
        objective = data.draw(st.sampled_from(["comfort", "road-holding", "speed"]))
        outcome(lambda: car.optimise(objective, vary=names or None, bounds=bounds or None))
    elif action == "sweep":
        speeds = data.draw(st.lists(NUMBERS, min_size=0, max_size=3))
        outcome(lambda: car.sweep("road-holding", speeds, vary=names or None))
    elif action == "simulate":
        # long enough to be accepted now and then, short enough to keep the run quick
        duration = data.draw(st.one_of(st.sampled_from([1e-4, 2.0, 15.0, 30.0]), NUMBERS))
        if isinstance(duration, (int, float)) and not isinstance(duration, bool):
            if duration == duration and duration > 60:
                duration = 60.0
        outcome(lambda: car.simulate(duration=duration, seed=data.draw(WHOLE)))
    elif action == "road":
        length = data.draw(st.one_of(st.sampled_from([10.0, 100.0, 1e12]), NUMBERS))
        dx = data.draw(st.one_of(st.sampled_from([0.1, 0.01, 1e-9]), NUMBERS))
        outcome(lambda: ridehold.road_profile(length, dx, road=data.draw(CLASSES), seed=data.draw(WHOLE)))
    else:
        if len(design) >= 2:
            x = (design[0], data.draw(st.lists(NUMBERS, max_size=3)))
            y = (data.draw(st.sampled_from(design)), data.draw(st.lists(NUMBERS, max_size=3)))
            outcome(lambda: car.grid("road-holding", x, y))
