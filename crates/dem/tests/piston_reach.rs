//! A bead reaches the pistons wherever their stroke takes them: the bead pass tests the
//! piston distance only for beads that the list build flagged within R + skin of the band a
//! piston sweeps, so these beads sit at the edge of that band, where the stroke's turning
//! point (x = ∓(Lx/2 − A), piston at rest) just reaches them or just misses them.

use granclust_dem::{SimConfig, World};

/// One bead at rest at distance `gap` (m, negative: an overlap at the turning point) beyond
/// the innermost reach of the left (`left`) or right piston, y = z = 0; its x velocity after
/// one period of the stroke.
fn vx_after_a_period(left: bool, gap: f64) -> f64 {
    let mut c = SimConfig::vipgran(1, 0.005, std::f64::consts::PI);
    c.threads = 1;
    let r = 0.5 * c.material.diameter;
    let inner = 0.5 * c.cell.lx - c.amplitude - r - gap;
    let x = if left { -inner } else { inner };
    let setup = c.validate().expect("valid config");
    let steps = setup.steps_per_period();
    let mut w = World::from_state(setup, &[[x, 0.0, 0.0]], &[[0.0; 3]], &[[0.0; 3]])
        .expect("a bead inside the cell");
    w.advance(steps).expect("stable");
    w.vx()[0]
}

#[test]
fn a_bead_just_inside_the_pistons_stroke_is_struck() {
    // An overlap of R/100 at the turning point: pushed inwards, away from the piston.
    let r = 0.5 * SimConfig::default().material.diameter;
    let (left, right) = (
        vx_after_a_period(true, -0.01 * r),
        vx_after_a_period(false, -0.01 * r),
    );
    assert!(
        left > 0.0,
        "left piston: vx = {left} m/s after the stroke, expected > 0"
    );
    assert!(
        right < 0.0,
        "right piston: vx = {right} m/s after the stroke, expected < 0"
    );
}

#[test]
fn a_bead_just_outside_the_pistons_stroke_stays_at_rest() {
    let r = 0.5 * SimConfig::default().material.diameter;
    for left in [true, false] {
        let vx = vx_after_a_period(left, 0.01 * r);
        assert_eq!(
            vx, 0.0,
            "left = {left}: the piston never reaches the bead, vx = {vx}"
        );
    }
}
