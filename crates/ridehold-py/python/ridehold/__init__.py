"""ridehold: comfort and road holding of passive suspensions on ISO 8608 roads.

Every number is computed by the ridehold Rust crates; every result is the dict that the
command line prints with ``--json`` (``ridehold eval --json`` for :meth:`Vehicle.evaluate`,
``ridehold optimise --json`` for :meth:`Vehicle.optimise`, ...), so both give the same keys
and the same numbers.

Errors: :class:`ValueError` for bad input (a vehicle file, a parameter name, a bound), with
the command line's one-line message; :class:`NumericalError` (a subclass of :class:`Error`)
for a result that cannot be certified, an unstable system or an output without a stationary
variance; :class:`Error` for an infeasible constraint, a constrained optimisation that stalled
(rates run towards 0 in a degenerate problem) or a failed optimiser. A number of another type
(a bool, a string) raises :class:`TypeError` naming the keyword; a number out of range
(``10**400``, a negative seed or thread count) a :class:`ValueError` naming it.

Ctrl-C interrupts a long :meth:`Evaluator.evaluate`, :meth:`Vehicle.optimise`,
:meth:`Vehicle.sweep`, :meth:`Vehicle.pareto` or :meth:`Vehicle.simulate` within a fraction of
a second (:class:`KeyboardInterrupt`): each checks Python's signals between blocks of work.
"""

from ._ridehold import MODELS, Error, Evaluator, NumericalError, Vehicle, road_fit, road_profile

__all__ = ["MODELS", "Error", "Evaluator", "NumericalError", "Vehicle", "road_fit", "road_profile"]
__version__ = "0.1.0"
