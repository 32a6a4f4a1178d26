"""Type stubs of the ridehold package (the compiled module ridehold._ridehold)."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

MODELS: List[str]
__version__: str

class Error(Exception):
    """An infeasible constraint, a constrained optimisation that stalled (rates run towards 0
    in a degenerate problem), or a failed optimiser."""

class NumericalError(Error):
    """A result that cannot be certified, an unstable system, a value beyond double
    precision, or an output without a stationary variance."""

Bounds = Mapping[str, Tuple[Optional[float], Optional[float]]]

class Vehicle:
    """A vehicle on a road: the contents of a vehicle file."""

    @staticmethod
    def from_toml(path: Union[str, "PathLike[str]"]) -> "Vehicle":
        """Reads a vehicle file (the command line's TOML format)."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Vehicle":
        """A vehicle from a dict with a vehicle file's keys (sections as nested dicts)."""
    @property
    def model(self) -> str:
        """quarter-car, half-car-roll, half-car-pitch or full-car."""
    @property
    def speed(self) -> float:
        """The speed [m/s]."""
    def parameters(self) -> Dict[str, float]:
        """Every named parameter and its value [SI]."""
    def design_parameters(self) -> List[str]:
        """The springs, dampers and bars an optimiser may vary."""
    def with_parameters(self, values: Mapping[str, float]) -> "Vehicle":
        """A copy with the named parameters set, validated like a vehicle file."""
    def with_road(
        self,
        speed: Optional[float] = None,
        road: Optional[str] = None,
        gd_n0: Optional[float] = None,
        correlation: Optional[str] = None,
        waviness: Optional[float] = None,
        cutoff: Optional[float] = None,
    ) -> "Vehicle":
        """A copy on another road (ISO 8608 class or Gd(n0) [m^3], waviness, cut-off
        [cycle/m]) or at another speed."""
    def evaluate(self) -> Dict[str, Any]:
        """J1, J2, the head's components and every wheel, as ``ridehold eval --json``."""
    def spectrum(
        self, f_min: float = 0.1, f_max: float = 100.0, points: int = 400
    ) -> Dict[str, Any]:
        """One-sided PSDs of every output, as ``ridehold spectrum --json``."""
    def report(self, path: str) -> str:
        """Writes the self-contained HTML report of ``ridehold report`` to ``path``."""
    def modes(self) -> Dict[str, Any]:
        """The vibration modes and the static checks, as ``ridehold modes --json``."""
    def evaluator(
        self,
        parameters: Sequence[str],
        threads: Optional[int] = None,
        weighted: bool = False,
        outputs: Optional[Sequence[str]] = None,
    ) -> "Evaluator":
        """A vectorised evaluator of J1 and J2 (and the ISO 2631-1 total when ``weighted``)
        over the named design parameters; ``outputs`` adds a column per constrainable output
        (``suspension_deflection.WHEEL``, ``tyre_load.WHEEL``, ``tyre_load_ratio.WHEEL``)."""
    def optimise(
        self,
        objective: str,
        vary: Optional[Sequence[str]] = None,
        bounds: Optional[Bounds] = None,
        constraints: Optional[Sequence[str]] = None,
    ) -> Dict[str, Any]:
        """The optimum of "comfort" or "road-holding", as ``ridehold optimise --json``."""
    def sweep(
        self,
        objective: str,
        speeds: Union[Sequence[float], npt.NDArray[np.float64]],
        vary: Optional[Sequence[str]] = None,
        bounds: Optional[Bounds] = None,
        constraints: Optional[Sequence[str]] = None,
    ) -> List[Dict[str, Any]]:
        """The optimum at every speed [m/s], as ``ridehold sweep --json``."""
    def pareto(
        self,
        points: int = 11,
        vary: Optional[Sequence[str]] = None,
        bounds: Optional[Bounds] = None,
        constraints: Optional[Sequence[str]] = None,
        comfort: str = "comfort",
    ) -> Dict[str, Any]:
        """The comfort ("comfort" J1 or "comfort-iso2631") / road-holding front, as
        ``ridehold pareto --json``."""
    def grid(
        self,
        objective: str,
        x: Tuple[str, Sequence[float]],
        y: Tuple[str, Sequence[float]],
    ) -> Dict[str, Any]:
        """J over a grid of two parameters, as ``ridehold grid --json``."""
    def simulate(
        self, duration: float = 1200.0, seed: int = 1, runs: int = 1, profile: Optional[str] = None
    ) -> Dict[str, Any]:
        """A time-domain simulation against the covariance, as ``ridehold simulate --json``:
        ``duration`` [s] at least ten periods of the slowest mode, ``seed`` from 0 to
        2**64 - 1, ``runs`` independent drives (``--seeds``; their mean and its standard
        error; with 1, standard errors from batch means). Every value carries
        ``standard_error`` and ``standard_score``; ``agrees`` says whether each covariance
        value lies within three standard errors plus the band's 0.5 %. With ``profile`` (the
        path of a measured profile, CSV ``x,z`` or ``x,z_left,z_right``), the car is driven over
        it as ``ridehold simulate --profile``; duration and runs are then not given."""

class Evaluator:
    """J1 and J2 over chosen design parameters, for many designs at once."""

    @property
    def parameters(self) -> List[str]:
        """The columns of :meth:`evaluate`'s input."""
    @property
    def columns(self) -> List[str]:
        """The columns of :meth:`evaluate`'s output: j1, j2, iso2631 when weighted, the outputs."""
    def evaluate(
        self, values: Union[npt.ArrayLike, npt.NDArray[np.float64]]
    ) -> npt.NDArray[np.float64]:
        """J1 [m/s^2] and J2 [N] of every row of an (N, len(parameters)) array (anything
        ``numpy.asarray`` turns into float64 rows): an (N, 2) array, (N, 3) with the ISO 2631-1
        weighted total [m/s^2] for a weighted evaluator; releases the GIL and runs the rows in
        parallel, in blocks between which Ctrl-C (KeyboardInterrupt) is honoured."""

def road_fit(path: str) -> Dict[str, Any]:
    """A measured profile (CSV ``x,z`` or ``x,z_left,z_right`` in metres, evenly spaced)
    classified by ISO 8608, as ``ridehold road-fit --json``: per track the class and Gd(n0)
    with w = 2, the fitted waviness and its Gd(n0), each with a 95 % interval, and the
    coherence of two tracks per third octave."""

def road_profile(
    length: float,
    dx: float,
    road: Optional[str] = None,
    gd_n0: Optional[float] = None,
    band: Optional[Tuple[float, float]] = None,
    seed: int = 1,
    waviness: float = 2.0,
    cutoff: float = 0.0,
) -> npt.NDArray[np.float64]:
    """A synthesised ISO 8608 road profile [m] at spacing dx [m], as ``ridehold road``."""
