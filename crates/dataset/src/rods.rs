//! One run of rods (`granclust simulate --shape spherocylinder`, Python's `simulate(shape=…)`):
//! the rod engine (`granclust-rods`) from a [`RunConfig`] and an aspect ratio, the periods frame
//! by frame with a hook per frame (the CLI's dump, Python's frames), the bead criteria at ℓ = 1
//! (where the rods are beads: the sphere limit), the KS criterion of the rods' own packing
//! profile at every ℓ ([`RodKs`]), and the [`RodRunRecord`]. The one loop of both callers, as
//! [`crate::run_point`] is for beads.

use std::time::Instant;

use glam::DVec3;
use granclust_analysis::{CriteriaConfig, Trajectory, TrajectoryCriteria, ks_delta};
use granclust_rods::config::{DampingMass, RodConfig, RodSetup, Shape, rods_at_bead_fill};
use granclust_rods::record::{RodKs, RodRunRecord};
use granclust_rods::{RodWorld, order, slab};

use crate::RunConfig;
use crate::record::RunRecord;
use crate::run::RunError;

/// The rod configuration of a run: `cfg` with `n_rods` rods (default: the fill fraction of
/// `cfg.n_particles` beads) of aspect ratio `aspect_ratio`, validated. Errors name the value,
/// the range and the fix.
pub fn setup(
    cfg: &RunConfig,
    threads: usize,
    aspect_ratio: f64,
    n_rods: Option<usize>,
) -> Result<RodSetup, String> {
    granclust_rods::config::check_aspect_ratio(aspect_ratio).map_err(|e| e.to_string())?;
    if n_rods == Some(0) {
        return Err("rods = 0 is invalid: allowed 1 or more; give a positive number of rods, or leave it out to fill as the beads of n_particles do".into());
    }
    if cfg.periods == 0 {
        return Err("periods = 0: a run needs at least 1 period; use e.g. 120".into());
    }
    if aspect_ratio == 1.0 && cfg.transient >= cfg.periods {
        return Err(format!(
            "transient = {} with periods = {}: the criteria of ℓ = 1 need analysed periods; use fewer transient periods",
            cfg.transient, cfg.periods
        ));
    }
    let mut base = crate::run::sim_config(cfg, threads);
    base.n_particles = n_rods.unwrap_or_else(|| rods_at_bead_fill(cfg.n_particles, aspect_ratio));
    RodConfig {
        base,
        aspect_ratio,
        damping_mass: DampingMass::Apparent,
    }
    .validate()
    .map_err(|e| e.to_string())
}

/// Runs `setup` for `cfg.periods` periods. `on_frame(f, world)` is called after insertion
/// (f = 0) and after every frame f = 1 ..= periods × frames_per_period; an error from it stops
/// the run. `n_beads_equivalent` is the bead count whose fill the rods take (None when the rod
/// count was given).
pub fn run(
    setup: RodSetup,
    cfg: &RunConfig,
    n_beads_equivalent: Option<usize>,
    on_frame: &mut dyn FnMut(u64, &RodWorld) -> Result<(), String>,
) -> Result<RodRunRecord, String> {
    run_loop(setup, cfg, n_beads_equivalent, None, on_frame).map(|o| o.record)
}

/// Caging of rods inside a run ([`run_point`]): set-Voronoi cells at `surface_spacing` × the rod
/// radius, built on the frames of every `cfg.caging_every`-th analysed period at every
/// `phase_stride`-th phase (the set-Voronoi cells cost ~1 s a frame for 534 rods at h = r on one
/// core, 7 × that at r/2: on every phase of 6 periods they would cost three times the engine).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunCaging {
    /// The spacing of the surface points, as a fraction of the rod radius.
    pub surface_spacing: f64,
    /// Cells on phases 0, s, 2s, … of a caging period.
    pub phase_stride: u32,
}

/// The caging of a rod run in a sweep or explore folder: h = r (the caged share of 534 rods of
/// ℓ = 5 in a cluster, 0.0805, is the same at h = r and r/2: docs/physics.md §6), 10 phases of
/// the 60 (ψ = 0°, 36°, …).
pub const RUN_CAGING: RunCaging = RunCaging {
    surface_spacing: 1.0,
    phase_stride: 6,
};

/// What a rod run measured beside its [`RodRunRecord`]: the sweep's record needs it.
struct Outcome {
    record: RodRunRecord,
    /// δ(ψ) per phase over the fixed window.
    delta_fixed: Vec<f64>,
    /// The phase-averaged packing-fraction profile, phases × slices.
    profile: Vec<Vec<f64>>,
    /// Per analysed period: δmin of its frames, the caged shares of its caging frames.
    series: Vec<granclust_analysis::PeriodCriteria>,
    /// Per analysed period: mean kinetic energy (translation + rotation) over its frames.
    periods: Vec<crate::record::PeriodStats>,
    /// Per caging phase (0, s, 2s, …): the caged share averaged over the caging periods.
    caged: Vec<f64>,
    /// The largest caged share of one frame, and its phase (rad).
    caged_frame: Option<(f64, f64)>,
    criteria_seconds: f64,
}

fn run_loop(
    setup: RodSetup,
    cfg: &RunConfig,
    n_beads_equivalent: Option<usize>,
    caging: Option<RunCaging>,
    on_frame: &mut dyn FnMut(u64, &RodWorld) -> Result<(), String>,
) -> Result<Outcome, String> {
    let t0 = Instant::now();
    let aspect_ratio = setup.shape.aspect_ratio();
    let spf = setup.steps_per_frame();
    let fpp = setup.base().frames_per_period;
    let fill_fraction = setup.fill_fraction();
    let dt = setup.dt();
    let mut world = RodWorld::new(setup).map_err(|e| e.to_string())?;
    // At ℓ = 1 the rods are beads: the bead criteria apply to them (the sphere limit).
    let mut criteria = if aspect_ratio == 1.0 {
        let c = world.setup().base();
        Some(
            TrajectoryCriteria::new(Trajectory {
                config: CriteriaConfig {
                    phases: fpp as usize,
                    caging_every: cfg.caging_every as usize,
                    ..CriteriaConfig::default()
                },
                cell: [c.cell.lx, c.cell.ly, c.cell.lz],
                amplitude: c.amplitude,
                frequency: c.frequency,
                phase_shift: c.phase_shift,
                transient_periods: cfg.transient as usize,
                phase_tolerance: 1e-6,
            })
            .map_err(|e| e.to_string())?,
        )
    } else {
        None
    };
    let radius = world.setup().shape.radius;
    let radii = vec![radius; world.len()];
    let half_cell = 0.5 * world.setup().base().cell.lx;
    let mut ks = ProfileKs::new(fpp as usize, &CriteriaConfig::default());
    let mut nematic = order::NematicAccumulator::new(fpp as usize, order::NEMATIC_SLABS);
    on_frame(0, &world)?;
    let frames = cfg.periods as u64 * fpp as u64;
    let first_analysed = cfg.transient as u64 * fpp as u64;
    let analysed_periods = cfg.periods.saturating_sub(cfg.transient) as usize;
    let mut series: Vec<granclust_analysis::PeriodCriteria> = (0..analysed_periods)
        .map(|period| granclust_analysis::PeriodCriteria {
            period,
            delta_min: None,
            delta_min_phase: None,
            caged_mean: None,
            caged_max: None,
            caged_max_phase: None,
        })
        .collect();
    let mut energy = vec![(0.0, 0usize); analysed_periods];
    let stride = caging.map_or(1, |c| c.phase_stride.max(1)) as u64;
    let caging_phases = (fpp as u64).div_ceil(stride) as usize;
    let mut caged_sum = vec![(0.0, 0usize); caging_phases];
    let mut caged_in_period = vec![0usize; analysed_periods];
    let mut caged_frame: Option<(f64, f64)> = None;
    let mut criteria_seconds = 0.0;
    let tau = std::f64::consts::TAU;
    for f in 1..=frames {
        world.advance(spf).map_err(|e| e.to_string())?;
        if f >= first_analysed {
            let tc = Instant::now();
            // The frame's place on the phase grid, as the beads' (`granclust_analysis::frame_slot`).
            let phase = (f % fpp as u64) as usize;
            let w = world.walls_at(world.time());
            let ends = rod_ends(&world);
            let delta = ks.add(phase, &ends, radius, (w[0], w[1]), (-half_cell, half_cell));
            nematic.add(phase, world.positions(), world.axes(), (w[0], w[1]));
            let period = ((f - first_analysed) / fpp as u64) as usize;
            if period < analysed_periods {
                let psi = tau * phase as f64 / fpp as f64;
                let s = &mut series[period];
                if s.delta_min.is_none_or(|d| delta < d) {
                    s.delta_min = Some(delta);
                    s.delta_min_phase = Some(psi);
                }
                energy[period].0 += world.kinetic_energy();
                energy[period].1 += 1;
                if let Some(c) = caging
                    && period.is_multiple_of(cfg.caging_every.max(1) as usize)
                    && (phase as u64).is_multiple_of(stride)
                {
                    let packing =
                        rod_packing(world.time(), &ends, radius, w, c.surface_spacing * radius)?;
                    let share = caged_share(&packing, CriteriaConfig::default().caged_threshold);
                    let slot = &mut caged_sum[phase / stride as usize];
                    slot.0 += share;
                    slot.1 += 1;
                    if caged_frame.is_none_or(|(m, _)| share > m) {
                        caged_frame = Some((share, psi));
                    }
                    let n = caged_in_period[period] as f64;
                    s.caged_mean = Some((s.caged_mean.unwrap_or(0.0) * n + share) / (n + 1.0));
                    caged_in_period[period] += 1;
                    if s.caged_max.is_none_or(|m| share > m) {
                        s.caged_max = Some(share);
                        s.caged_max_phase = Some(psi);
                    }
                }
            }
            criteria_seconds += tc.elapsed().as_secs_f64();
        }
        if let Some(tc) = criteria.as_mut() {
            let p = world.positions();
            let (x, y, z): (Vec<f64>, Vec<f64>, Vec<f64>) = (
                p.iter().map(|v| v.x).collect(),
                p.iter().map(|v| v.y).collect(),
                p.iter().map(|v| v.z).collect(),
            );
            tc.add(world.time(), &x, &y, &z, &radii)
                .map_err(|e| format!("the criteria refused frame {f}: {e:?}"))?;
        }
        on_frame(f, &world)?;
    }
    let wall = t0.elapsed().as_secs_f64();
    let found = criteria
        .map(|tc| tc.finish())
        .transpose()
        .map_err(|e| e.to_string())?;
    let n_rods = world.len();
    let c = world.setup().base().cell.clone();
    let profile = ks.packing_profile(c.ly * c.lz);
    let delta_fixed = ks.fixed_deltas().unwrap_or_default();
    let record = RodRunRecord {
        version: crate::version(),
        shape: Shape::Spherocylinder { aspect_ratio },
        n_rods,
        n_beads_equivalent,
        fill_fraction,
        amplitude_mm: cfg.amplitude_mm,
        phase_shift_pi: cfg.phase_shift_pi,
        frequency_hz: cfg.frequency_hz,
        periods: cfg.periods,
        seed: cfg.seed,
        dt,
        steps: world.steps(),
        wall_seconds: wall,
        particle_steps_per_second: n_rods as f64 * world.steps() as f64 / wall,
        threads: 1,
        translational_energy: world.translational_energy(),
        rotational_energy: world.rotational_energy(),
        order_along_drive: order::along_drive(world.axes()),
        nematic_order: Some(order::nematic(world.axes())),
        delta_min: found.as_ref().map(|c| c.delta_min),
        phi_caged: found.as_ref().map(|c| c.phi_caged),
        ks: ks.finish(),
        nematic_profile: nematic.finish(),
        config: world.setup().config().clone(),
    };
    let first_time = cfg.transient as f64 / cfg.frequency_hz;
    Ok(Outcome {
        record,
        delta_fixed,
        profile,
        series,
        periods: energy
            .iter()
            .enumerate()
            .map(|(p, &(e, n))| crate::record::PeriodStats {
                time: first_time + p as f64 / cfg.frequency_hz,
                kinetic_energy: e / n.max(1) as f64,
                // The rod engine keeps no overlap statistics per frame; its own instability
                // test (`RodWorld::advance`) stops a run whose overlap grows too large.
                max_overlap: 0.0,
            })
            .collect(),
        caged: caged_sum
            .iter()
            .map(|&(s, n)| s / n.max(1) as f64)
            .collect(),
        caged_frame,
        criteria_seconds,
    })
}

/// One rod run of a sweep or explore folder (`cfg.shape` a spherocylinder, `cfg.n_particles`
/// the beads whose fill the rods take): the rod engine, the rods' KS criterion, their caging
/// on set-Voronoi cells ([`RUN_CAGING`]) and the nematic order, as a [`RunRecord`] whose
/// criteria are the rods' (the dataset CSV, `study`, explore and `report` read it as a bead
/// record) and whose `rods` field holds the rods' own figures.
pub fn run_point(cfg: &RunConfig, threads: usize) -> Result<RunRecord, RunError> {
    let Shape::Spherocylinder { aspect_ratio } = cfg.shape else {
        return Err(RunError::Config(
            "a rod run needs physics.shape = { kind = \"spherocylinder\", aspect_ratio = … }"
                .into(),
        ));
    };
    if cfg.transient >= cfg.periods {
        return Err(RunError::Config(format!(
            "transient = {} with periods = {}: the criteria need analysed periods; use fewer transient periods",
            cfg.transient, cfg.periods
        )));
    }
    let ticks = crate::host::CpuTicks::now();
    let setup = setup(cfg, 1, aspect_ratio, None).map_err(RunError::Config)?;
    let collision_time = setup.collision_time();
    // The set-Voronoi cells run on `threads` threads (the engine of rods on one).
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Failed(e.to_string()))?;
    let out = pool
        .install(|| {
            run_loop(
                setup,
                cfg,
                Some(cfg.n_particles),
                Some(RUN_CAGING),
                &mut |_, _| Ok(()),
            )
        })
        .map_err(RunError::Failed)?;
    let r = out.record;
    let ks = r.ks.clone().ok_or_else(|| {
        RunError::Failed("the rods' KS criterion has a phase without frames".into())
    })?;
    let stride = RUN_CAGING.phase_stride as f64;
    let tau = std::f64::consts::TAU;
    let fpp = cfg.frames_per_period as f64;
    let (p_caged, phi_caged) =
        out.caged
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |best, (p, &v)| {
                if v > best.1 { (p, v) } else { best }
            });
    let caging = &granclust_criteria::CAGING;
    let state = |cluster: bool| if cluster { "cluster" } else { "gas" }.to_string();
    Ok(RunRecord {
        config: cfg.clone(),
        seed: cfg.seed,
        version: r.version.clone(),
        dt: r.dt,
        collision_time,
        steps: r.steps,
        wall_seconds: r.wall_seconds,
        criteria_seconds: out.criteria_seconds,
        particle_steps_per_second: r.particle_steps_per_second,
        threads,
        host_cpu_percent: crate::host::HostCpu::since(ticks),
        fill_fraction: r.fill_fraction,
        delta_min: ks.delta_min,
        delta_min_phase: ks.delta_min_phase,
        delta_min_fixed: ks.delta_min_fixed,
        phi_caged,
        phi_caged_phase: tau * p_caged as f64 * stride / fpp,
        delta_min_frame: Some(ks.delta_min_frame),
        delta_min_frame_phase: frame_min_phase(&out.series, ks.delta_min_frame),
        phi_caged_frame: out.caged_frame.map(|c| c.0),
        phi_caged_frame_phase: out.caged_frame.map(|c| c.1),
        state_ks: ks.state_ks.clone(),
        state_caging: state(caging.is_cluster(phi_caged)),
        delta: ks.delta.clone(),
        delta_fixed: out.delta_fixed,
        caged_fraction: out.caged,
        profile: out.profile,
        frames: Vec::new(),
        periods: out.periods,
        immobile_layers: None,
        transport_ratio: None,
        dynamics: None,
        series: out.series,
        prefixes: Vec::new(),
        stopped_after: None,
        stop_decision: None,
        rods: Some(RodSummary {
            aspect_ratio,
            n_rods: r.n_rods,
            caging: RUN_CAGING,
            translational_energy: r.translational_energy,
            rotational_energy: r.rotational_energy,
            order_along_drive: r.order_along_drive,
            nematic_order: r.nematic_order.unwrap_or(f64::NAN),
            nematic_profile: r.nematic_profile,
        }),
    })
}

/// The phase of the frame-wise δmin `frame_min`: that of the first period whose own minimum it
/// is, or ψ = 0 when no analysed period holds it — the closing frame at the end of the last
/// period, which the rods' KS also takes (on phase 0) and the per-period series does not.
fn frame_min_phase(series: &[granclust_analysis::PeriodCriteria], frame_min: f64) -> Option<f64> {
    let in_series = series
        .iter()
        .find(|s| s.delta_min == Some(frame_min))
        .and_then(|s| s.delta_min_phase);
    Some(in_series.unwrap_or(0.0))
}

/// The rods' own figures in a sweep's [`RunRecord`] ([`run_point`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RodSummary {
    /// ℓ = (L + d)/d.
    pub aspect_ratio: f64,
    /// Rods in the cell (the fill of `config.n_particles` beads).
    pub n_rods: usize,
    /// How the caging criterion was sampled.
    pub caging: RunCaging,
    /// Translational kinetic energy at the end (J).
    pub translational_energy: f64,
    /// Rotational kinetic energy at the end (J).
    pub rotational_energy: f64,
    /// ⟨P₂(u·x̂)⟩ at the end.
    pub order_along_drive: f64,
    /// The nematic order S at the end.
    pub nematic_order: f64,
    /// The nematic order per phase and slab between the pistons over the analysed frames.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nematic_profile: Option<order::NematicProfile>,
}

/// The axis end points of every rod.
pub fn rod_ends(world: &RodWorld) -> Vec<(DVec3, DVec3)> {
    let half = 0.5 * world.setup().shape.length;
    world
        .positions()
        .iter()
        .zip(world.axes())
        .map(|(&c, &u)| (c - half * u, c + half * u))
        .collect()
}

/// The KS criterion of the rods' packing profile, accumulated frame by frame: per phase the
/// sums of the volume profiles over the piston gap and over the fixed window, and the smallest
/// δ of a single frame. δ is that of `granclust_analysis::ks_delta` (scale-free, so volumes
/// serve as well as packing fractions: within a phase every period has the same gap). The run
/// loop and `granclust analyze` of a rod dump use it.
pub struct ProfileKs {
    slices: usize,
    /// The KS significance α of the beads' criterion.
    alpha: f64,
    gap: Vec<f64>,
    fixed: Vec<f64>,
    /// Per phase, the sum over frames of each slice's packing fraction (volume over the
    /// slice's volume at that frame's gap, per m² of cross-section: [`Self::packing_profile`]
    /// divides by Ly Lz).
    packing: Vec<f64>,
    frames: Vec<usize>,
    frame_min: f64,
}

impl ProfileKs {
    /// An empty accumulator for `phases` phases, with the slices and α of `config`.
    pub fn new(phases: usize, config: &CriteriaConfig) -> Self {
        let slices = config.slices;
        Self {
            slices,
            alpha: config.alpha,
            gap: vec![0.0; phases * slices],
            fixed: vec![0.0; phases * slices],
            packing: vec![0.0; phases * slices],
            frames: vec![0; phases],
            frame_min: f64::INFINITY,
        }
    }

    /// Adds one frame at `phase`: rods with axis ends `ends` and radius `radius`, the piston gap
    /// `gap` and the fixed window `fixed` (x ranges, m). Returns the frame's own δ.
    pub fn add(
        &mut self,
        phase: usize,
        ends: &[(DVec3, DVec3)],
        radius: f64,
        gap: (f64, f64),
        fixed: (f64, f64),
    ) -> f64 {
        let k = self.slices;
        let mut row = vec![0.0; k];
        slab::add_volume_profile(ends, radius, gap.0, gap.1, &mut row);
        let delta = ks_delta(&row, self.alpha).delta;
        self.frame_min = self.frame_min.min(delta);
        let width = (gap.1 - gap.0) / k as f64;
        for ((s, p), v) in self.gap[phase * k..(phase + 1) * k]
            .iter_mut()
            .zip(&mut self.packing[phase * k..(phase + 1) * k])
            .zip(&row)
        {
            *s += v;
            *p += v / width;
        }
        slab::add_volume_profile(
            ends,
            radius,
            fixed.0,
            fixed.1,
            &mut self.fixed[phase * k..(phase + 1) * k],
        );
        self.frames[phase] += 1;
        delta
    }

    /// The phase-averaged packing-fraction profile (phases × slices) of a cell of cross-section
    /// `cross_section` (Ly Lz, m²); a phase without frames is a row of zeros.
    pub fn packing_profile(&self, cross_section: f64) -> Vec<Vec<f64>> {
        let k = self.slices;
        self.frames
            .iter()
            .enumerate()
            .map(|(p, &n)| {
                self.packing[p * k..(p + 1) * k]
                    .iter()
                    .map(|s| s / (n.max(1) as f64 * cross_section))
                    .collect()
            })
            .collect()
    }

    /// δ(ψ) per phase over the fixed window; `None` until every phase has a frame.
    pub fn fixed_deltas(&self) -> Option<Vec<f64>> {
        if self.frames.contains(&0) {
            return None;
        }
        Some(self.deltas(&self.fixed))
    }

    fn deltas(&self, sums: &[f64]) -> Vec<f64> {
        let k = self.slices;
        self.frames
            .iter()
            .enumerate()
            .map(|(p, &n)| {
                let row: Vec<f64> = sums[p * k..(p + 1) * k]
                    .iter()
                    .map(|s| s / n as f64)
                    .collect();
                ks_delta(&row, self.alpha).delta
            })
            .collect()
    }

    /// `None` until every phase has a frame.
    pub fn finish(&self) -> Option<RodKs> {
        if self.frames.contains(&0) {
            return None;
        }
        let (delta, fixed) = (self.deltas(&self.gap), self.deltas(&self.fixed));
        let first_min = |v: &[f64]| {
            v.iter().enumerate().fold(
                (0, f64::INFINITY),
                |best, (p, &d)| if d < best.1 { (p, d) } else { best },
            )
        };
        let (p_min, delta_min) = first_min(&delta);
        Some(RodKs {
            delta_min,
            delta_min_phase: std::f64::consts::TAU * p_min as f64 / self.frames.len() as f64,
            delta_min_fixed: first_min(&fixed).1,
            delta_min_frame: self.frame_min,
            delta,
            state_ks: if delta_min < 0.0 { "cluster" } else { "gas" }.to_string(),
        })
    }
}

/// Set-Voronoi caging of rods: the local packing fraction of each rod, its volume over its
/// set-Voronoi cell (the points of the box closer to its surface than to any other rod's:
/// `granclust_analysis::set_voronoi` on surface points spaced `spacing` apart, from
/// `granclust_rods::surface`), with the caged threshold of the beads (docs/physics.md §6 says
/// what it means for rods). `walls` are the six walls (x−, x+, y−, y+, z−, z+) at the frame's
/// `time`; surface points outside them (a rod pressed into a wall by its overlap) are left out,
/// the cell being bounded by the walls anyway. At ℓ = 1 the cells tend to the beads' Voronoi
/// cells as the spacing shrinks (`crates/dataset/tests/rod_caging.rs`).
pub fn set_voronoi_packing(
    time: f64,
    ends: &[(DVec3, DVec3)],
    radius: f64,
    walls: [f64; 6],
    spacing: f64,
) -> Result<Vec<f64>, String> {
    if !(spacing > 0.0 && spacing <= radius) {
        return Err(format!(
            "surface spacing {spacing:e} m: need 0 < spacing ≤ the rod radius {radius:e} m; use the radius / 4 or finer"
        ));
    }
    let inside = |p: &DVec3| {
        walls[0] < p.x
            && p.x < walls[1]
            && walls[2] < p.y
            && p.y < walls[3]
            && walls[4] < p.z
            && p.z < walls[5]
    };
    let mut sample = Vec::new();
    let (mut x, mut y, mut z, mut owner) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // The sample's rings are co-circular and share an axis, which makes the Voronoi vertices of
    // a ring's points degenerate (every bisector of two points of a ring holds the axis); the
    // clipping of `granclust_analysis` has no tolerance for such ties and loses volume on them
    // (the cells' sum misses the box by ~1e-3). A deterministic shift of each point by at most
    // 1e-3 of the spacing breaks the ties; it moves a cell face by at most that much, well below
    // the sampling's own error (docs/physics.md §6).
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut jitter = || {
        let mut unit = || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        1e-3 * spacing * DVec3::new(unit(), unit(), unit())
    };
    for (k, &(p0, p1)) in ends.iter().enumerate() {
        sample.clear();
        granclust_rods::surface::sample(p0, p1, radius, spacing, &mut sample);
        for p in sample.iter_mut() {
            *p += jitter();
        }
        for p in sample.iter().filter(|p| inside(p)) {
            x.push(p.x);
            y.push(p.y);
            z.push(p.z);
            owner.push(k as u32);
        }
    }
    let cells = granclust_analysis::set_voronoi::set_voronoi_volumes(
        time,
        &x,
        &y,
        &z,
        &owner,
        ends.len(),
        granclust_analysis::Walls::from_array(walls),
    )
    .map_err(|e| e.to_string())?;
    Ok(ends
        .iter()
        .zip(&cells)
        .map(|((p0, p1), v)| {
            let rod = granclust_rods::Spherocylinder {
                radius,
                length: p0.distance(*p1),
            };
            rod.volume() / v
        })
        .collect())
}

/// The local packing fraction of each rod in a run: at ℓ = 1 (every rod a ball, its two ends one
/// point) from the exact set-Voronoi cells of equal balls, the Voronoi cells of the centres (the
/// beads' cells, SPEC §2), so that rods of ℓ = 1 give the beads' caging exactly; else
/// [`set_voronoi_packing`] at `spacing`.
pub fn rod_packing(
    time: f64,
    ends: &[(DVec3, DVec3)],
    radius: f64,
    walls: [f64; 6],
    spacing: f64,
) -> Result<Vec<f64>, String> {
    if !ends.iter().all(|(a, b)| a == b) {
        return set_voronoi_packing(time, ends, radius, walls, spacing);
    }
    let (x, y, z): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        ends.iter().map(|e| e.0.x).collect(),
        ends.iter().map(|e| e.0.y).collect(),
        ends.iter().map(|e| e.0.z).collect(),
    );
    let radii = vec![radius; ends.len()];
    let frame = granclust_analysis::Frame {
        time,
        x: &x,
        y: &y,
        z: &z,
        radius: &radii,
        walls: granclust_analysis::Walls::from_array(walls),
    };
    let cells = granclust_analysis::voronoi_volumes(&frame).map_err(|e| e.to_string())?;
    let ball = granclust_rods::Spherocylinder {
        radius,
        length: 0.0,
    }
    .volume();
    Ok(cells.iter().map(|v| ball / v).collect())
}

/// The share of rods whose set-Voronoi packing fraction ([`set_voronoi_packing`]) exceeds
/// `threshold` (0.285 for the beads, SPEC §2).
pub fn caged_share(packing: &[f64], threshold: f64) -> f64 {
    packing.iter().filter(|&&p| p > threshold).count() as f64 / packing.len().max(1) as f64
}
