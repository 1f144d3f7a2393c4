//! Adaptive sampling of the gas–cluster boundary: round 0 is a maximin Latin
//! hypercube of the box ([`design`]); each later round fits, per criterion, a Gaussian
//! process to the criterion's value ([`gp`]) and runs the candidates where the predicted
//! state is most likely wrong, a batch kept apart by the kernel's correlation
//! ([`acquire`]). [`oracle`] replays an existing dataset as the simulator and measures the
//! learning curve. Independent of the engine: the CLI feeds it run results.

pub mod acquire;
pub mod design;
pub mod domain;
pub mod gp;
pub mod oracle;
pub mod propose;

pub use acquire::{Criterion, Surrogate, SurrogateOptions};
pub use domain::{Axis, Domain};
pub use gp::{FitOptions, Gp, Hyper, Posterior};

/// splitmix64 (Steele, Lea & Flood 2014): derives independent seeds from one.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
