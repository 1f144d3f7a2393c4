//! Typed errors of the engine: bad configuration ([`ConfigError`]) and a run that
//! became unstable ([`StepError`]). Every message names the value, the allowed range
//! and the fix.

use thiserror::Error;

/// A configuration that cannot be simulated. Returned by [`crate::SimConfig::validate`]
/// and [`crate::World::new`]; never a panic.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// A quantity outside its allowed range (negative, zero, non-finite, ...).
    #[error("{name} = {value} is invalid: allowed {allowed}; {fix}")]
    OutOfRange {
        /// Name of the configuration field (as in the TOML/JSON config).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
        /// What to do about it.
        fix: String,
    },
    /// The number of particles is zero.
    #[error(
        "n_particles = {n} is invalid: allowed 1 or more; pass a positive number of particles (e.g. 2214)"
    )]
    NoParticles {
        /// The value given.
        n: usize,
    },
    /// More particles than random sequential insertion can place without overlap.
    #[error(
        "n_particles = {n} gives a fill fraction {fill:.4} of the insertion volume, above the insertable maximum {max_fill:.2}; use at most {max_n} particles"
    )]
    TooManyParticles {
        /// The value given.
        n: usize,
        /// Fill fraction of the insertion volume with n particles.
        fill: f64,
        /// Largest insertable fill fraction.
        max_fill: f64,
        /// Largest insertable number of particles.
        max_n: usize,
    },
    /// Random insertion gave up before placing every particle.
    #[error(
        "could only insert {placed} of {n} particles without overlap after {attempts} attempts; use fewer particles (at most about {placed})"
    )]
    InsertionFailed {
        /// Particles placed.
        placed: usize,
        /// Particles requested.
        n: usize,
        /// Random trials made.
        attempts: u64,
    },
    /// The pistons come too close to each other during a period.
    #[error(
        "amplitude = {amplitude} m with phase shift {phase_shift} rad brings the pistons within {min_gap:.6} m of each other (limit {limit} m = 10 d); use an amplitude of at most {max_amplitude:.6} m"
    )]
    PistonsTooClose {
        /// Piston amplitude A (m).
        amplitude: f64,
        /// Phase shift θ (rad).
        phase_shift: f64,
        /// Smallest gap Lx − 2A|sin(θ/2)| (m).
        min_gap: f64,
        /// Smallest allowed gap, 10 d (m).
        limit: f64,
        /// Largest amplitude that keeps the gap above the limit (m).
        max_amplitude: f64,
    },
    /// The time step is above a tenth of the Hertz collision time.
    #[error(
        "dt = {dt} s is above a tenth of the Hertz collision time ({limit:.4e} s = tc/10, tc = {tc:.4e} s at the largest expected impact speed); use dt = {suggested:.4e} s or `auto`"
    )]
    DtTooLarge {
        /// The time step given (s).
        dt: f64,
        /// tc/10 (s).
        limit: f64,
        /// The collision time tc (s).
        tc: f64,
        /// The automatic time step (s).
        suggested: f64,
    },
    /// Explicit particle state of the wrong length or placed outside the cell.
    #[error("particle state is invalid: {0}")]
    BadState(String),
    /// The rayon thread pool could not be built.
    #[error("could not start {threads} worker threads: {message}; use --threads 1")]
    ThreadPool {
        /// Threads requested.
        threads: usize,
        /// The pool builder's message.
        message: String,
    },
}

/// The simulation became unstable. Names the step and the particle.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StepError {
    /// A position, velocity or force became NaN or infinite.
    #[error(
        "step {step}: particle {particle} has a non-finite {quantity}; the run is unstable, reduce dt (try half)"
    )]
    NotFinite {
        /// Step at which it was detected.
        step: u64,
        /// Particle index (0-based).
        particle: usize,
        /// Which quantity.
        quantity: &'static str,
    },
    /// A bead's centre left the cell (crossed a wall or a piston).
    #[error(
        "step {step}: particle {particle} at ({x:.6e}, {y:.6e}, {z:.6e}) m left the cell; reduce dt (try half)"
    )]
    OutsideCell {
        /// Step at which it was detected.
        step: u64,
        /// Particle index (0-based).
        particle: usize,
        /// Position x (m).
        x: f64,
        /// Position y (m).
        y: f64,
        /// Position z (m).
        z: f64,
    },
    /// An overlap above `max_overlap_fraction` of the diameter (default 10 %).
    #[error(
        "step {step}: particle {particle} overlaps {other} by {overlap:.4e} m, above the limit {limit:.4e} m ({fraction} of d). \
         A head-on Hertz impact of this material reaches that overlap at about {impact_speed:.2} m/s: \
         either a bead really hit this fast (a physical impact, e.g. Fermi acceleration in a dilute gas; \
         accept it with a larger max_overlap_fraction, or use a stiffer material or a weaker drive), \
         or, if dt was overridden, the integration is unstable (use the auto dt)"
    )]
    Overlap {
        /// Step at which it was detected.
        step: u64,
        /// Particle index (0-based).
        particle: usize,
        /// The other body: `particle J` or a wall name.
        other: String,
        /// The overlap (m).
        overlap: f64,
        /// The limit (m).
        limit: f64,
        /// The limit as a fraction of d (`SimConfig::max_overlap_fraction`).
        fraction: f64,
        /// Head-on impact speed at which an undamped Hertz contact of this pair type
        /// (bead–bead or bead–wall) reaches the limit (m/s).
        impact_speed: f64,
    },
}
