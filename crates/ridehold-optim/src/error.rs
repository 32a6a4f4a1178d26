use ridehold_response::ResponseError;
use ridehold_vehicle::VehicleError;
use thiserror::Error;

/// Everything that can go wrong in an optimisation or a study.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum OptimError {
    /// A parameter to vary is not one of the model's design parameters.
    #[error("{name:?} is not a design parameter of the {model} model; design parameters: {known}")]
    NotADesignParameter {
        /// The name given.
        name: String,
        /// The model.
        model: &'static str,
        /// The model's design parameters.
        known: String,
    },
    /// A bound names a parameter that is not varied.
    #[error("bound on {name:?}, which is not varied")]
    BoundOnFixedParameter {
        /// The name given.
        name: String,
    },
    /// A lower bound at or above the upper bound, or a bound that is negative or not finite.
    #[error("bounds on {name}: {reason}")]
    BadBounds {
        /// The parameter.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// Nothing to vary.
    #[error("no parameter to vary")]
    NothingToVary,
    /// A name given twice in one list: a parameter to vary, a bound or a constraint. Varying a
    /// parameter twice would apply each change twice; two bounds or limits on one name leave
    /// which one holds to the order of the list.
    #[error("{name:?} is given more than once among the {list}")]
    Repeated {
        /// The list it is repeated in.
        list: NameList,
        /// The name given twice.
        name: String,
    },
    /// A range (sweep, grid) that is empty or malformed.
    #[error("bad range for {what}: {reason}")]
    BadRange {
        /// What the range is for.
        what: String,
        /// What is wrong.
        reason: String,
    },
    /// A constraint that names no output of the model, or has a bad limit.
    #[error("{name}: {reason}")]
    BadConstraint {
        /// The constraint's name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// The constraints cannot all be met: the one furthest from its limit at the end.
    #[error("{name} <= {limit} cannot be met: {}", if *.least { format!("the least {name} reachable within the bounds given is {value:.6e}") } else { format!("the best design found still has {name} = {value:.6e} (within the bounds given)") })]
    Infeasible {
        /// The constraint's name.
        name: String,
        /// Its limit.
        limit: f64,
        /// Its value: the least reachable when `least`, else at the best design found.
        value: f64,
        /// Whether `value` is the least the constraint's quantity reaches over the varied
        /// parameters and their bounds (a $J_1$ or $J_2$ limit: minimised alone), not the
        /// value at the augmented Lagrangian's best design.
        least: bool,
    },
    /// The constraints were not met because the iteration stalled where the objective pulled
    /// rates towards 0 (a degenerate problem, such as comfort with one axle's travel free):
    /// no design met within the limits, and none of the stalled design's neighbours along the
    /// descent could be certified. Not a proof that the limits cannot be met.
    #[error("{name} <= {limit} was not met: the iteration stalled at {name} = {value:.6e} with {} run towards 0, a degenerate problem (the objective keeps falling as they vanish); limit the travel they leave free, or give them a lower bound", .collapsed.join(", "))]
    Stalled {
        /// The constraint furthest from its limit at the end.
        name: String,
        /// Its limit.
        limit: f64,
        /// Its value at the stalled design.
        value: f64,
        /// The varied rates that ran towards 0 (below $10^{-3}$ of their start).
        collapsed: Vec<String>,
    },
    /// A load case that cannot take part in a multi-case optimisation
    /// ([`crate::optimise_cases`]).
    #[error("{}{reason}", if .name.is_empty() { String::new() } else { format!("case {name}: ") })]
    BadCase {
        /// The case's name ("" when there is no case).
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A tolerance study's input that cannot be used ([`crate::tolerance_study`]).
    #[error("{name}: {reason}")]
    BadTolerance {
        /// The parameter or the setting.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// The optimiser itself failed.
    #[error("the optimiser failed: {0}")]
    Solver(String),
    /// A response error.
    #[error(transparent)]
    Response(#[from] ResponseError),
    /// A vehicle error.
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
}

/// The lists of names an optimisation takes, for [`OptimError::Repeated`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum NameList {
    /// The parameters to vary ([`crate::Options::vary`]).
    Varied,
    /// The bounds ([`crate::Options::bounds`]).
    Bounds,
    /// The constraints ([`crate::Options::constraints`]).
    Constraints,
    /// The load cases ([`crate::optimise_cases`]).
    Cases,
    /// The tolerances ([`crate::tolerance_study`]).
    Tolerances,
}

impl std::fmt::Display for NameList {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            NameList::Varied => "parameters to vary",
            NameList::Bounds => "bounds",
            NameList::Constraints => "constraints",
            NameList::Cases => "load cases",
            NameList::Tolerances => "tolerances",
        })
    }
}

/// The first name of `names` that occurs twice, with [`OptimError::Repeated`] for `list`.
///
/// # Errors
/// [`OptimError::Repeated`].
pub(crate) fn refuse_repeats<'a>(
    list: NameList,
    names: impl IntoIterator<Item = &'a str>,
) -> Result<(), OptimError> {
    let mut seen: Vec<&str> = Vec::new();
    for name in names {
        if seen.contains(&name) {
            return Err(OptimError::Repeated {
                list,
                name: name.to_string(),
            });
        }
        seen.push(name);
    }
    Ok(())
}
