//! The physics validation suite: every check compares the engine with closed-form
//! theory (never with its own earlier output). `granclust validate` prints these
//! checks; `cargo test --release -p granclust-dem` asserts each of them.

use serde::Serialize;

pub mod gas;
pub mod impact;
pub mod sticking;
pub mod structure;

/// How a measured value is compared with theory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// |measured − theory| ≤ tolerance · |theory|.
    Relative,
    /// |measured − theory| ≤ tolerance.
    Absolute,
    /// measured < theory (tolerance unused).
    Below,
}

/// One validation check.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// What is checked.
    pub name: String,
    /// Measured value.
    pub measured: f64,
    /// Theory value.
    pub theory: f64,
    /// Tolerance (relative or absolute per `criterion`).
    pub tolerance: f64,
    /// How measured and theory are compared.
    pub criterion: Criterion,
    /// Unit of measured and theory ("" when dimensionless).
    pub unit: &'static str,
    /// Whether it passed.
    pub pass: bool,
    /// Where the theory value comes from, or a failure's cause.
    pub note: String,
}

impl Check {
    /// A check, evaluated now.
    pub fn new(
        name: impl Into<String>,
        measured: f64,
        theory: f64,
        tolerance: f64,
        criterion: Criterion,
        unit: &'static str,
        note: impl Into<String>,
    ) -> Self {
        let pass = match criterion {
            Criterion::Relative => (measured - theory).abs() <= tolerance * theory.abs(),
            Criterion::Absolute => (measured - theory).abs() <= tolerance,
            Criterion::Below => measured < theory,
        };
        Self {
            name: name.into(),
            measured,
            theory,
            tolerance,
            criterion,
            unit,
            pass,
            note: note.into(),
        }
    }

    /// A check that could not run (the simulation failed): fails, with the reason.
    pub fn failed(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            measured: f64::NAN,
            theory: f64::NAN,
            tolerance: 0.0,
            criterion: Criterion::Absolute,
            unit: "",
            pass: false,
            note: reason.into(),
        }
    }
}

/// A named group of checks.
pub type Suite = (&'static str, fn() -> Vec<Check>);

/// Every suite, cheapest first. The last one (`ten_periods`) runs N = 5643 for ten
/// periods (≈ 10⁵ steps, tens of seconds in release).
pub fn suites() -> Vec<Suite> {
    vec![
        ("head-on impacts", impact::head_on_checks),
        ("oblique impacts", impact::oblique_checks),
        ("oblique sticking", sticking::sticking_checks),
        ("newton", structure::newton_checks),
        ("neighbours", structure::neighbour_checks),
        ("pistons", structure::piston_checks),
        ("energy", gas::energy_checks),
        ("determinism", gas::determinism_checks),
        ("ten periods", gas::ten_period_checks),
    ]
}

/// Runs every suite and returns all checks.
pub fn run_all() -> Vec<Check> {
    suites().into_iter().flat_map(|(_, f)| f()).collect()
}
