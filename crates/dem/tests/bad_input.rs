//! Bad configurations are typed errors naming the value, the range and the fix.

use granclust_dem::{ConfigError, DtChoice, SimConfig, World};

fn err(c: SimConfig) -> ConfigError {
    c.validate().expect_err("must be refused")
}

#[test]
fn zero_particles_are_refused() {
    let e = err(SimConfig::vipgran(0, 0.005, std::f64::consts::PI));
    assert!(matches!(e, ConfigError::NoParticles { .. }), "{e}");
}

#[test]
fn more_particles_than_insertable_are_refused_with_the_maximum() {
    let e = err(SimConfig::vipgran(200_000, 0.005, std::f64::consts::PI));
    match e {
        ConfigError::TooManyParticles { max_n, .. } => assert!(max_n > 5643 && max_n < 200_000),
        other => panic!("{other}"),
    }
}

#[test]
fn non_positive_or_huge_amplitude_is_refused() {
    assert!(matches!(
        err(SimConfig::vipgran(100, 0.0, std::f64::consts::PI)),
        ConfigError::OutOfRange {
            name: "amplitude",
            ..
        }
    ));
    assert!(matches!(
        err(SimConfig::vipgran(100, -1e-3, std::f64::consts::PI)),
        ConfigError::OutOfRange {
            name: "amplitude",
            ..
        }
    ));
    let e = err(SimConfig::vipgran(100, 0.016, std::f64::consts::PI));
    match e {
        ConfigError::PistonsTooClose { max_amplitude, .. } => {
            assert!((max_amplitude - 0.015).abs() < 1e-12)
        }
        other => panic!("{other}"),
    }
    // In phase the gap never closes: a large amplitude is allowed.
    assert!(SimConfig::vipgran(100, 0.016, 0.0).validate().is_ok());
}

#[test]
fn material_out_of_range_is_refused() {
    let mut c = SimConfig::default();
    c.material.restitution = 0.0;
    assert!(matches!(
        err(c.clone()),
        ConfigError::OutOfRange {
            name: "material.restitution",
            ..
        }
    ));
    c.material.restitution = 1.2;
    assert!(matches!(
        err(c),
        ConfigError::OutOfRange {
            name: "material.restitution",
            ..
        }
    ));
    let mut c = SimConfig::default();
    c.material.friction = -0.1;
    assert!(matches!(
        err(c),
        ConfigError::OutOfRange {
            name: "material.friction",
            ..
        }
    ));
    let mut c = SimConfig::default();
    c.material.poisson_ratio = 0.5;
    assert!(matches!(
        err(c),
        ConfigError::OutOfRange {
            name: "material.poisson_ratio",
            ..
        }
    ));
    let c = SimConfig {
        frequency: f64::NAN,
        ..SimConfig::default()
    };
    assert!(matches!(
        err(c),
        ConfigError::OutOfRange {
            name: "frequency",
            ..
        }
    ));
}

#[test]
fn dt_above_a_tenth_of_the_collision_time_is_refused_with_the_suggestion() {
    let mut c = SimConfig::default();
    let auto = c.validate().expect("default is valid");
    c.dt = DtChoice::Fixed(auto.collision_time() / 5.0);
    match err(c.clone()) {
        ConfigError::DtTooLarge { suggested, .. } => assert_eq!(suggested, auto.dt()),
        other => panic!("{other}"),
    }
    c.dt = DtChoice::Fixed(auto.collision_time() / 20.0);
    assert!(c.validate().is_ok());
}

#[test]
fn auto_dt_fits_an_integer_number_of_steps_per_frame_and_forty_per_collision() {
    let s = SimConfig::vipgran(5643, 0.005, std::f64::consts::PI)
        .validate()
        .expect("valid");
    let frame = 1.0 / (15.0 * 60.0);
    assert!((s.dt() * s.steps_per_frame() as f64 - frame).abs() < 1e-15);
    assert!(s.collision_time() / s.dt() >= 40.0);
    assert!((s.fill_fraction() - 0.0821).abs() < 5e-4);
}

#[test]
fn unknown_config_fields_are_refused() {
    let r: Result<SimConfig, _> = serde_json::from_str(r#"{"n_particles": 10, "bogus": 1}"#);
    assert!(r.is_err());
    let c: SimConfig =
        serde_json::from_str(r#"{"n_particles": 10, "dt": {"fixed": 1e-6}}"#).expect("parses");
    assert_eq!(c.dt, DtChoice::Fixed(1e-6));
}

#[test]
fn dump_has_the_lammps_items() {
    let s = SimConfig::vipgran(5, 0.005, 1.0).validate().expect("valid");
    let w = World::new(s).expect("inserts");
    let mut buf = Vec::new();
    w.write_lammps_dump(&mut buf).expect("writes");
    let t = String::from_utf8(buf).expect("utf8");
    let lines: Vec<&str> = t.lines().collect();
    // ITEM: TIME first, as LAMMPS writes it with `dump_modify time yes`.
    assert_eq!(lines[0], "ITEM: TIME");
    assert_eq!(lines[1].parse::<f64>().expect("time"), w.time());
    let lines = &lines[2..];
    assert_eq!(lines[0], "ITEM: TIMESTEP");
    assert_eq!(lines[2], "ITEM: NUMBER OF ATOMS");
    assert_eq!(lines[3], "5");
    assert_eq!(lines[4], "ITEM: BOX BOUNDS ff ff ff");
    assert_eq!(lines[8], "ITEM: ATOMS id type x y z vx vy vz radius");
    assert_eq!(lines.len(), 14);
    let first: Vec<f64> = lines[9]
        .split_whitespace()
        .map(|v| v.parse().expect("number"))
        .collect();
    assert_eq!(first[0], 1.0);
    assert_eq!(first[2], w.x()[0]);
    assert_eq!(first[8], 5e-4);
}

#[test]
fn max_overlap_fraction_outside_zero_to_half_is_refused() {
    for f in [0.0, -0.1, 0.6, f64::NAN] {
        let c = SimConfig {
            max_overlap_fraction: f,
            ..SimConfig::default()
        };
        assert!(
            matches!(
                err(c),
                ConfigError::OutOfRange {
                    name: "max_overlap_fraction",
                    ..
                }
            ),
            "{f}"
        );
    }
}

/// A bead hitting a wall at 2 m/s overlaps it by more than 10 % of d (Hertz: the
/// limit is reached at about 1.2 m/s bead–wall for Y = 5 MPa): the error names that
/// speed and the remedies, and a larger `max_overlap_fraction` accepts the impact.
#[test]
fn fast_physical_impact_reports_the_limit_speed_and_a_larger_limit_accepts_it() {
    use granclust_dem::{PistonMotion, StepError};
    let run = |fraction: f64| {
        let c = SimConfig {
            n_particles: 1,
            piston_motion: PistonMotion::Fixed,
            max_overlap_fraction: fraction,
            ..SimConfig::default()
        };
        let setup = c.validate().expect("valid");
        let steps = (1e-3 / setup.dt()) as u64;
        let mut w = World::from_state(setup, &[[0.0, 0.014, 0.0]], &[[0.0, 2.0, 0.0]], &[[0.0; 3]])
            .expect("state");
        w.advance(steps)
    };
    match run(0.10) {
        Err(e @ StepError::Overlap { impact_speed, .. }) => {
            assert!((1.1..1.3).contains(&impact_speed), "{impact_speed}");
            let text = e.to_string();
            assert!(
                text.contains("max_overlap_fraction") && !text.contains("try half"),
                "{text}"
            );
        }
        other => panic!("expected an overlap error, got {other:?}"),
    }
    assert!(run(0.3).is_ok());
}
