//! The state a caller sees does not depend on how the steps were grouped, nor on the
//! Verlet skin: the engine writes x(t) and v(t) into their public arrays only at the
//! end of each `advance`, and a list rebuild changes which pairs are scanned, never
//! which ones touch; nor on where the load balance cuts the threads' shares
//! (`world/balance.rs`); nor on which thread runs a share (`keep_warm` in `world/step.rs`).

use granclust_dem::{SimConfig, World};

fn world(skin_diameters: f64) -> World {
    world_on(skin_diameters, 2)
}

fn world_on(skin_diameters: f64, threads: usize) -> World {
    // A dense enough cell that pairs touch within a few hundred steps.
    let mut c = SimConfig::vipgran(2000, 0.005, std::f64::consts::PI);
    c.threads = threads;
    c.skin_diameters = skin_diameters;
    World::new(c.validate().expect("valid config")).expect("inserted")
}

/// Every public per-bead array, as bits.
fn snapshot(w: &World) -> Vec<Vec<u64>> {
    let (wx, wy, wz) = w.spin();
    [w.x(), w.y(), w.z(), w.vx(), w.vy(), w.vz(), wx, wy, wz]
        .iter()
        .map(|a| a.iter().map(|v| v.to_bits()).collect())
        .collect()
}

#[test]
fn one_advance_equals_single_steps_bit_for_bit() {
    let mut grouped = world(0.4);
    let mut single = world(0.4);
    grouped.advance(700).expect("stable");
    grouped.advance(500).expect("stable");
    for _ in 0..1200 {
        single.step().expect("stable");
    }
    assert_eq!(grouped.step_count(), single.step_count());
    assert!(single.contact_count() > 0, "the test needs contacts");
    assert_eq!(snapshot(&grouped), snapshot(&single));
    assert_eq!(
        grouped.kinetic_energy().to_bits(),
        single.kinetic_energy().to_bits()
    );
    assert_eq!(
        grouped.elastic_energy().to_bits(),
        single.elastic_energy().to_bits()
    );
}

#[test]
fn results_do_not_depend_on_the_verlet_skin() {
    let mut thin = world(0.15);
    let mut thick = world(0.8);
    thin.advance(1200).expect("stable");
    thick.advance(1200).expect("stable");
    assert!(
        thin.rebuild_count() > thick.rebuild_count(),
        "the skins must give different rebuild schedules ({} vs {})",
        thin.rebuild_count(),
        thick.rebuild_count()
    );
    assert_eq!(snapshot(&thin), snapshot(&thick));
}

#[test]
fn results_do_not_depend_on_the_storage_order() {
    // Every list build renumbers the engine's arrays in cell order; extra builds at
    // other moments give other storage orders along the way.
    let mut renumbered = world(0.4);
    let mut plain = world(0.4);
    for _ in 0..6 {
        renumbered.advance(200).expect("stable");
        renumbered.rebuild_neighbours();
    }
    plain.advance(1200).expect("stable");
    assert!(renumbered.rebuild_count() > plain.rebuild_count());
    assert_eq!(snapshot(&renumbered), snapshot(&plain));
    // The per-bead views map back to ids: the neighbours of a bead are listed by id,
    // symmetrically.
    for i in 0..renumbered.len() {
        for &j in renumbered.neighbours(i) {
            assert!(renumbered.neighbours(j as usize).contains(&(i as u32)));
        }
    }
}

#[test]
fn an_instability_names_the_beads_by_their_public_index() {
    use granclust_dem::{PistonMotion, StepError};
    // Beads 1 and 2 collide head-on at 40 m/s, far above any physical speed of the
    // cell; the cell-ordered storage holds them as [0, 2, 1] (y, then x).
    let c = SimConfig {
        n_particles: 3,
        piston_motion: PistonMotion::Fixed,
        ..SimConfig::default()
    };
    let setup = c.validate().expect("valid");
    let pos = [
        [0.0, -0.005, 0.0],
        [0.0011, 0.005, 0.0],
        [-0.0011, 0.005, 0.0],
    ];
    let vel = [[0.0; 3], [-20.0, 0.0, 0.0], [20.0, 0.0, 0.0]];
    let mut w = World::from_state(setup, &pos, &vel, &[[0.0; 3]; 3]).expect("state");
    match w.advance(2000) {
        Err(StepError::Overlap {
            particle, other, ..
        }) => {
            assert_eq!((particle, other.as_str()), (1, "particle 2"));
        }
        other => panic!("expected a bead–bead overlap error, got {other:?}"),
    }
}

#[test]
fn a_bead_that_jumps_through_a_wall_is_reported_outside_the_cell() {
    use granclust_dem::{PistonMotion, StepError};
    // Bead 2 flies at 400 m/s towards the wall y+ = 15 mm, from the middle of the cell:
    // one step (5.5 µs) takes it 2.2 mm, so it is never seen touching the wall, only
    // beyond it. The other beads sit still far from everything.
    let c = SimConfig {
        n_particles: 3,
        piston_motion: PistonMotion::Fixed,
        ..SimConfig::default()
    };
    let setup = c.validate().expect("valid");
    let pos = [[0.0, -0.005, 0.0], [0.005, 0.0, 0.0], [-0.005, 0.0, 0.0]];
    let vel = [[0.0; 3], [0.0; 3], [0.0, 400.0, 0.0]];
    let mut w = World::from_state(setup, &pos, &vel, &[[0.0; 3]; 3]).expect("state");
    match w.advance(100) {
        Err(StepError::OutsideCell {
            particle, y, step, ..
        }) => {
            assert_eq!(particle, 2);
            assert!(y > 0.015, "{y}");
            assert!((2..=10).contains(&step), "{step}");
        }
        other => panic!("expected the bead outside the cell, got {other:?}"),
    }
}

#[test]
fn a_non_finite_velocity_is_reported_with_its_bead() {
    use granclust_dem::ConfigError;
    // The first force evaluation (at construction) runs the same checks as every step.
    let c = SimConfig {
        n_particles: 3,
        piston_motion: granclust_dem::PistonMotion::Fixed,
        ..SimConfig::default()
    };
    let setup = c.validate().expect("valid");
    let pos = [[0.0, -0.005, 0.0], [0.005, 0.0, 0.0], [-0.005, 0.0, 0.0]];
    let vel = [[0.0; 3], [0.0, 0.0, f64::NAN], [0.0; 3]];
    match World::from_state(setup, &pos, &vel, &[[0.0; 3]; 3]) {
        Err(ConfigError::BadState(text)) => {
            assert!(
                text.contains("particle 1") && text.contains("non-finite velocity"),
                "{text}"
            );
        }
        other => panic!("expected a non-finite velocity, got {other:?}"),
    }
    // The same for a spin only (it does not move the bead).
    let setup = c.validate().expect("valid");
    let spin = [[0.0; 3], [0.0; 3], [f64::INFINITY, 0.0, 0.0]];
    match World::from_state(setup, &pos, &[[0.0; 3]; 3], &spin) {
        Err(ConfigError::BadState(text)) => {
            assert!(
                text.contains("particle 2") && text.contains("non-finite velocity"),
                "{text}"
            );
        }
        other => panic!("expected a non-finite spin, got {other:?}"),
    }
}

/// Three beads in a cell with fixed pistons: bead 0 still, far from both others, and
/// beads 1 and 2 at `x` (m) on the cell's axis with velocities `vx` (m/s) along it.
fn three_beads(x: [f64; 2], vx: [f64; 2]) -> World {
    let c = SimConfig {
        n_particles: 3,
        piston_motion: granclust_dem::PistonMotion::Fixed,
        ..SimConfig::default()
    };
    let setup = c.validate().expect("valid");
    let pos = [[0.0, -0.01, 0.0], [x[0], 0.0, 0.0], [x[1], 0.0, 0.0]];
    let vel = [[0.0; 3], [vx[0], 0.0, 0.0], [vx[1], 0.0, 0.0]];
    World::from_state(setup, &pos, &vel, &[[0.0; 3]; 3]).expect("state")
}

#[test]
fn beads_meeting_from_beyond_the_list_cutoff_collide_as_with_a_list_built_every_step() {
    // Beads 1 and 2 close in head-on at 0.5 m/s each from 2R + skin + 0.02 d apart, so
    // their pair is not in the list at first. They touch once each has moved a little
    // more than half the skin, while the largest displacement is still below the skin:
    // the rebuild test must see that the two together may have closed the gap.
    let c = SimConfig::default();
    let d = c.material.diameter;
    let half = 0.5 * (d + c.skin_diameters * d + 0.02 * d);
    let mut lazy = three_beads([-half, half], [0.5, -0.5]);
    let mut eager = three_beads([-half, half], [0.5, -0.5]);
    for _ in 0..250 {
        lazy.advance(1).expect("stable");
        eager.advance(1).expect("stable");
        eager.rebuild_neighbours();
        assert_eq!(snapshot(&lazy), snapshot(&eager));
    }
    // They collided and rebounded (e = 0.85).
    assert!(lazy.vx()[1] < -0.4 && lazy.vx()[2] > 0.4, "{:?}", lazy.vx());
    assert!(lazy.rebuild_count() < eager.rebuild_count());
}

/// Three threads, whose shares move every 16 steps with the clock, against one thread
/// (one share, never moved): the same state bit for bit after 1500 steps.
#[test]
fn balanced_shares_change_no_bit() {
    let mut balanced = world_on(0.4, 3);
    let mut single = world_on(0.4, 1);
    balanced.advance(1500).expect("stable");
    single.advance(1500).expect("stable");
    assert!(single.contact_count() > 0, "the test needs contacts");
    assert_eq!(snapshot(&balanced), snapshot(&single));
    assert_eq!(balanced.contacts_opened(), single.contacts_opened());
    // Every share of the three-thread world worked and was timed; one thread reads no clock.
    let s = balanced.share_seconds();
    assert_eq!((s.pairs.len(), s.beads.len()), (3, 3));
    assert!(s.pairs.iter().chain(&s.beads).all(|t| *t > 0.0), "{s:?}");
    let one = single.share_seconds();
    assert!(
        one.pairs.iter().chain(&one.beads).all(|t| *t == 0.0),
        "{one:?}"
    );
}

/// Two threads (on a machine with two cores or more the second one stays in `keep_warm`,
/// taking the shares as they appear) against one, over many `advance` calls of a few steps
/// (each starts and ends the spinner) and list builds: the same state bit for bit.
#[test]
fn a_thread_kept_warm_changes_no_bit() {
    let mut two = world_on(0.4, 2);
    let mut one = world_on(0.4, 1);
    for _ in 0..60 {
        two.advance(25).expect("stable");
        one.advance(25).expect("stable");
    }
    assert!(one.contact_count() > 0, "the test needs contacts");
    assert!(two.rebuild_count() > 1, "the test needs list builds");
    assert_eq!(snapshot(&two), snapshot(&one));
    assert_eq!(two.contacts_opened(), one.contacts_opened());
}
