//! Clustering criteria of the VIP-Gran cell over frames (SPEC §2), from any source: the
//! granclust engine while it runs, a LAMMPS/LIGGGHTS text dump ([`dump`]), or tracked positions.
//!
//! - [`packing_profile`]: packing fraction along x in `k` slices, each bead's volume split
//!   exactly between the slices it straddles ([`sphere_slab_volume`]);
//! - [`ks_delta`]: Kolmogorov–Smirnov margin `δ = Kα/√k − Dmax` of a profile, with `Kα` from the
//!   Kolmogorov distribution for any α ([`kolmogorov_critical_value`]);
//! - [`voronoi_volumes`]: Voronoi cells of the bead centres bounded by the six walls, and the
//!   caged fraction ([`caged_fraction`]);
//! - [`set_voronoi::set_voronoi_volumes`]: set-Voronoi cells of bodies sampled on their surfaces
//!   (rods' caging);
//! - [`CriteriaAccumulator`]: all of it phase-averaged over the analysed periods → [`Criteria`]
//!   (δmin, δmin over the fixed window, φcaged, their phases and the two states).
//!
//! - [`DynamicsAccumulator`]: the dynamic observables (temperature profile, displacement
//!   over a period, collision rate, velocity kurtosis, the energy-transport ratio) → [`Dynamics`].
//!
//! The crate does not depend on the engine: it reads [`Frame`]s.

mod caging;
pub mod clipped_cell;
mod criteria;
pub mod dynamics;
/// The LAMMPS / LIGGGHTS dump reader ([`granclust_cell::dump`]: one reader for `analyze` and
/// the report's snapshots).
pub use granclust_cell::dump;
mod error;
mod frame;
mod ks;
mod profile;
pub mod set_voronoi;
pub mod trajectory;
mod voronoi;

pub use caging::{caged_fraction, is_caged, local_packing_fractions, sphere_volume};
pub use criteria::{
    Criteria, CriteriaAccumulator, CriteriaConfig, FrameWise, MAX_PHASES, MAX_SLICES, PREFIX_EVERY,
    PeriodCriteria, PrefixCriteria, State, frame_wise, min_margin,
};
pub use dynamics::{Dynamics, DynamicsAccumulator, DynamicsConfig, Motion, PeriodDynamics};
pub use error::AnalysisError;
pub use frame::{Frame, Walls, frame_slot};
pub use ks::{
    KsResult, histogram_counts, kolmogorov_critical_value, kolmogorov_survival, ks_delta,
};
pub use profile::{add_packing_profile, packing_profile, sphere_slab_volume};
pub use trajectory::{FrameRefusal, Placed, Trajectory, TrajectoryCriteria};
pub use voronoi::{
    VOLUME_SUM_TOLERANCE, caged_fraction_prefiltered, volume_sum_error, voronoi_volumes,
    voronoi_volumes_meshless,
};
