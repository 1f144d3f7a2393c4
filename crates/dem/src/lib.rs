//! # granclust-dem — the DEM engine of granclust
//!
//! Hertz–Mindlin spheres between two vibrating pistons (the VIP-Gran cell, SPEC §1):
//! `SimConfig` (serde, SI) → `SimConfig::validate` → [`SimSetup`] (δt, collision
//! times, pair constants) → [`World::new`] (random insertion) → [`World::step`] /
//! [`World::advance`].
//!
//! ```no_run
//! use granclust_dem::{SimConfig, World};
//! let setup = SimConfig::vipgran(2214, 0.005, std::f64::consts::PI).validate()?;
//! let mut world = World::new(setup)?;
//! world.advance(1000)?;
//! println!("t = {} s, KE = {} J", world.time(), world.kinetic_energy());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod config;
pub mod contact;
pub mod dump;
pub mod error;
pub mod hertz_theory;
pub mod insertion;
mod material;
pub mod neighbours;
pub mod state_file;
pub mod validation;
pub mod world;

pub use config::{Cell, DEFAULT_SEED, DtChoice, Material, PistonMotion, SimConfig, SimSetup};
pub use contact::{ContactLaw, PairConstants};
pub use error::{ConfigError, StepError};
pub use state_file::{BeadState, StateFileError, read_state, write_state};
pub use world::{ShareSeconds, World};
