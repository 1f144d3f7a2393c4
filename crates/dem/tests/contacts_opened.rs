//! The collision count of the dynamic observables (`World::contacts_opened`): a head-on
//! collision of two beads opens one contact, counted once for each bead, however many steps
//! the contact lasts and however many list builds happen during it; a third bead that
//! touches nobody counts none.

use granclust_dem::{SimConfig, World};

#[test]
fn a_head_on_collision_counts_one_contact_for_each_bead() {
    let mut c = SimConfig::vipgran(3, 0.005, std::f64::consts::PI);
    c.threads = 1;
    // A thin skin (each bead's own skin grows with its speed, up to three times half of
    // this), so that the list is built many times while the beads fly and touch.
    c.skin_diameters = 0.02;
    let setup = c.validate().expect("valid config");
    let d = setup.config().material.diameter;
    // Beads 0 and 1 approach along x at 0.5 m/s each, 2 d apart (gap d); bead 2 far away.
    let pos = [[-d, 0.0, 0.0], [d, 0.0, 0.0], [0.0, 0.01, 0.01]];
    let vel = [[0.5, 0.0, 0.0], [-0.5, 0.0, 0.0], [0.0; 3]];
    let dt = setup.dt();
    let mut w = World::from_state(setup, &pos, &vel, &[[0.0; 3]; 3]).expect("state");
    // Contact after (d)/1 m/s = 1 ms; run 3 ms, by single steps so that list builds and the
    // contact's many steps are all seen.
    let steps = (3e-3 / dt) as u64;
    let builds = w.rebuild_count();
    for _ in 0..steps {
        w.step().expect("stable");
    }
    assert_eq!(w.contacts_opened(), vec![1, 1, 0]);
    assert!(w.vx()[0] < 0.0 && w.vx()[1] > 0.0, "the beads rebounded");
    assert!(w.rebuild_count() > builds, "the test saw list builds");
}
