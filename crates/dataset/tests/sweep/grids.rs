//! The committed grids expand to what SPEC §3 and the issue ask for.

use granclust_dataset::grid::Grid;

fn committed(name: &str) -> Grid {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/").to_string() + name;
    Grid::from_file(std::path::Path::new(&path)).expect("committed grid is valid")
}

#[test]
fn reference_grid_is_the_693_points_of_spec_section_3() {
    let g = committed("vipgran-693.toml");
    assert_eq!(
        g.n_particles,
        [
            1834, 2214, 2595, 2976, 3357, 3738, 4119, 4500, 4881, 5262, 5643
        ]
    );
    assert_eq!(g.amplitude_mm, [2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]);
    let theta: Vec<f64> = (0..9).map(|i| i as f64 * 0.125).collect();
    assert_eq!(g.phase_shift_pi, theta);
    assert_eq!(g.grid_len(), 693);
    // The first 693 plan points are the grid, each (N, A, θ) once, with seed replica 0.
    let mut seen = std::collections::HashSet::new();
    for p in &g.points[..693] {
        assert_eq!((p.index, p.grid_index, p.replica), (p.index, p.index, 0));
        let c = &p.config;
        assert!(seen.insert((
            c.n_particles,
            c.amplitude_mm.to_bits(),
            c.phase_shift_pi.to_bits()
        )));
        assert_eq!((c.periods, c.transient, c.frames_per_period), (120, 60, 60));
        assert_eq!(c.dt_s, None);
        assert_eq!(c.frequency_hz, 15.0);
        // The overlap limit that data/README.md defends.
        assert_eq!(c.max_overlap_fraction, 0.25);
    }
    // The KS subset θ/π ∈ {0, 0.25, 0.5, 0.75, 1} is 385 of them.
    let ks = g.points[..693]
        .iter()
        .filter(|p| (p.config.phase_shift_pi * 4.0).fract() == 0.0)
        .count();
    assert_eq!(ks, 385);
    // Replicas: 20 or more points with 3 seeds in all, and every seed distinct.
    let replicas = &g.points[693..];
    let at: std::collections::HashSet<usize> = replicas.iter().map(|p| p.grid_index).collect();
    assert!(at.len() >= 20, "{} replica points", at.len());
    assert_eq!(replicas.len(), 2 * at.len());
    let mut seeds: Vec<u64> = g.points.iter().map(|p| p.config.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), g.points.len());
}

#[test]
fn quick_grid_is_four_short_points() {
    let g = committed("quick.toml");
    assert_eq!(g.points.len(), 4);
    for p in &g.points {
        let c = &p.config;
        assert!((200..=400).contains(&c.n_particles));
        assert!(c.periods <= 3 && c.transient == 1 && c.frames_per_period == 12);
    }
}

/// The protocol study compares protocols run by the same points and seeds, so that the
/// shorter protocols at the same δt are exact prefixes of the full runs.
#[test]
fn protocol_study_grids_share_points_and_seeds_and_differ_only_in_protocol() {
    for set in ["", "transition-"] {
        let full = committed(&format!("protocol/{set}full.toml"));
        assert_eq!(
            (full.spec.protocol.periods, full.spec.protocol.transient),
            (120, 60)
        );
        assert!(full.points.len() >= 3);
        for other in ["short", "mid", "short-half-dt"] {
            let g = committed(&format!("protocol/{set}{other}.toml"));
            assert_eq!(g.points.len(), full.points.len(), "{set}{other}");
            for (a, b) in full.points.iter().zip(&g.points) {
                let (a, b) = (&a.config, &b.config);
                assert_eq!(
                    (a.n_particles, a.amplitude_mm, a.phase_shift_pi, a.seed),
                    (b.n_particles, b.amplitude_mm, b.phase_shift_pi, b.seed),
                    "{set}{other}"
                );
                assert_eq!(a.max_overlap_fraction, b.max_overlap_fraction);
                assert_eq!(a.frames_per_period, b.frames_per_period);
            }
        }
    }
    // Four points (3 seeds each) plus the transition point: at least 4 points, 3 seeds.
    let main = committed("protocol/full.toml");
    assert_eq!(main.points.len(), 4 * 3);
    // Half δt is half of the engine's auto δt at every point.
    let half = committed("protocol/short-half-dt.toml");
    let short = committed("protocol/short.toml");
    for (h, s) in half.points.iter().zip(&short.points) {
        let auto = granclust_dataset::run::sim_config(&s.config, 1)
            .validate()
            .unwrap()
            .dt();
        let rel = (h.config.dt_s.unwrap() - auto / 2.0).abs() / auto;
        assert!(rel < 1e-12, "half δt off by {rel:e} of auto δt {auto:e}");
    }
}
