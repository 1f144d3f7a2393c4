//! Every validation check must pass; a failure prints the measured and theory values.

use granclust_dem::validation::{self, Check};

fn assert_all(checks: Vec<Check>) {
    assert!(!checks.is_empty());
    let failed: Vec<String> = checks
        .iter()
        .filter(|c| !c.pass)
        .map(|c| {
            format!(
                "{}: measured {:e}, theory {:e}, tolerance {:e} ({:?}); {}",
                c.name, c.measured, c.theory, c.tolerance, c.criterion, c.note
            )
        })
        .collect();
    assert!(failed.is_empty(), "failed checks:\n{}", failed.join("\n"));
}

/// Head-on impacts: e within 1 % of 0.85; e = 1: Hertz duration and δmax within 2 %.
#[test]
fn head_on_impacts_match_hertz_and_restitution() {
    assert_all(validation::impact::head_on_checks());
}

/// Oblique impact on a wall: sliding impulse ratio = μ, sticking below μ, L_c conserved.
#[test]
fn oblique_impacts_follow_sliding_and_sticking_regimes() {
    assert_all(validation::impact::oblique_checks());
}

/// Oblique impact on a wall while it sticks: rebound velocity and spin within 1 % of the
/// Hertz–Mindlin contact ODE (Maw et al. 1976), for G = 1 MPa and G = Y/2(1+ν), μ = 10 and 0.4.
#[test]
fn oblique_sticking_impacts_follow_the_hertz_mindlin_ode() {
    assert_all(validation::sticking::sticking_checks());
}

/// F_ij = −F_ji bit for bit for every pair of a dense random packing.
#[test]
fn pair_forces_obey_newtons_third_law() {
    assert_all(validation::structure::newton_checks());
}

/// The Verlet list equals an O(N²) brute force; no touching pair is ever missing.
#[test]
fn neighbour_list_equals_brute_force() {
    assert_all(validation::structure::neighbour_checks());
}

/// The pistons follow the closed form x(t) and its derivative.
#[test]
fn pistons_follow_closed_form_motion() {
    assert_all(validation::structure::piston_checks());
}

/// e = 1, μ = 0: energy conserved to 1e-4 over 10⁵ steps.
#[test]
fn elastic_frictionless_gas_conserves_energy() {
    assert_all(validation::gas::energy_checks());
}

/// Same seed → bit-identical results, also across thread counts.
#[test]
fn same_seed_gives_identical_runs_for_any_thread_count() {
    assert_all(validation::gas::determinism_checks());
}

/// N = 5643, A = 5 mm, θ = π: ten periods, every bead stays inside the cell.
#[test]
fn ten_periods_of_the_densest_cell_stay_inside() {
    assert_all(validation::gas::ten_period_checks());
}
