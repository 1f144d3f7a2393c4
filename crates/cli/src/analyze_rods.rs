//! `granclust analyze` on a dump of rods (`granclust simulate --shape spherocylinder --dump`,
//! or any LAMMPS dump with OVITO's `quatw quati quatj quatk` and `shapex shapey shapez`
//! columns): the rods' shape, their orientational order per frame (the nematic order S and
//! ⟨P₂(u·x̂)⟩, `granclust_rods::order`), with velocities their translational energy, and the KS
//! criterion of their packing profile (`granclust_dataset::rods::ProfileKs`, as a rod run
//! computes it live) where the analysed frames cover every phase, and the caging criterion on
//! set-Voronoi cells (`granclust_dataset::rods::set_voronoi_packing`, docs/physics.md §6): per
//! frame the share of rods whose volume over set-Voronoi cell exceeds --caged-threshold, on
//! every --caging-every-th analysed period; φcaged is, as for beads, the largest over the phases
//! of the mean share at that phase, and the frame-wise φcaged the largest share of one frame.
//! A rod dump of ℓ = 1 (shapez = 0) is a dump of beads and goes the bead way.

use std::path::PathBuf;
use std::process::ExitCode;

use glam::{DQuat, DVec3};
use granclust_analysis::dump::DumpFrame;
use granclust_rods::{Spherocylinder, order};
use serde::Serialize;

use crate::analyze::{Args, frame_time, scale_lengths, write_atomically};
use crate::error::bad_input;

/// The shape of every rod in a dump.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct RodShape {
    /// Radius r = shapex (m).
    pub radius_m: f64,
    /// Cylinder length L = shapez (m).
    pub length_m: f64,
    /// ℓ = (L + 2r)/(2r).
    pub aspect_ratio: f64,
}

/// The rods of a frame: `None` for a dump without the orientation and shape columns, or whose
/// shapes are all of length 0 (beads, ℓ = 1); an error for shapes a spherocylinder cannot have
/// or for rods of different shapes in one dump.
pub fn rod_shape(d: &DumpFrame) -> Result<Option<RodShape>, String> {
    let Some(shape) = &d.shape else {
        return Ok(None);
    };
    if d.orientation.is_none() && shape[2].iter().any(|&l| l != 0.0) {
        // Rods (a cylinder length) without their axes: their criteria need the orientations.
        return Err(format!(
            "{}: frame {} (TIMESTEP {}) has rods (shapez = {} > 0) but no orientation columns: the rod criteria \
             need each rod's axis; dump `quatw quati quatj quatk` beside `shapex shapey shapez` (as `granclust \
             simulate --shape spherocylinder --dump` and OVITO write them)",
            d.file,
            d.index_in_file,
            d.timestep,
            shape[2].iter().find(|&&l| l != 0.0).copied().unwrap_or(0.0)
        ));
    }
    let Some(_) = &d.orientation else {
        return Ok(None);
    };
    if shape[2].iter().all(|&l| l == 0.0) {
        return Ok(None);
    }
    let (r, l) = (shape[0][0], shape[2][0]);
    let here = format!(
        "{}: frame {} (TIMESTEP {})",
        d.file, d.index_in_file, d.timestep
    );
    if !(r.is_finite() && r > 0.0 && l.is_finite() && l >= 0.0) {
        return Err(format!(
            "{here}: shapex = {r}, shapez = {l}: a spherocylinder needs a radius shapex > 0 and a cylinder length shapez >= 0"
        ));
    }
    for i in 0..d.len() {
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(r);
        if !(same(shape[0][i], r) && same(shape[1][i], r) && same(shape[2][i], l)) {
            return Err(format!(
                "{here}: rod id {} has shape ({}, {}, {}), the first ({r}, {r}, {l}): analyze takes rods of one shape \
                 (shapex = shapey = r, shapez = L) per dump",
                d.id[i], shape[0][i], shape[1][i], shape[2][i]
            ));
        }
    }
    Ok(Some(RodShape {
        radius_m: r,
        length_m: l,
        aspect_ratio: (l + 2.0 * r) / (2.0 * r),
    }))
}

/// One analysed frame of rods.
#[derive(Serialize)]
struct RodFrame {
    time_s: f64,
    nematic_order: f64,
    order_along_drive: f64,
    /// Σ m v²/2 (J), with velocities.
    #[serde(skip_serializing_if = "Option::is_none")]
    translational_energy: Option<f64>,
    /// The share of caged rods (set-Voronoi), on the frames of caging periods.
    #[serde(skip_serializing_if = "Option::is_none")]
    caged_share: Option<f64>,
}

/// The caging criterion of rods on set-Voronoi cells.
#[derive(Serialize)]
struct RodCaging {
    /// Largest over the phases of the mean caged share at that phase.
    phi_caged: f64,
    /// The phase of `phi_caged` (rad).
    phi_caged_phase: f64,
    /// Largest caged share of a single frame.
    phi_caged_frame: f64,
    /// "cluster" when `phi_caged` exceeds --phi-caged-threshold, else "gas".
    state_caging: String,
    /// Surface point spacing (m) and frames the cells were built on.
    surface_spacing_m: f64,
    frames: usize,
}

/// What `--out` writes for rods.
#[derive(Serialize)]
struct RodRecord<'a> {
    granclust_version: &'static str,
    input: &'a Args,
    files: Vec<String>,
    frames_read: usize,
    frames_skipped_transient: usize,
    rods: usize,
    shape: RodShape,
    /// Means over the analysed frames.
    nematic_order_mean: f64,
    order_along_drive_mean: f64,
    /// The KS criterion of the rods' packing profile (absent when a phase has no frame).
    #[serde(skip_serializing_if = "Option::is_none")]
    ks: Option<granclust_rods::record::RodKs>,
    /// The nematic order per phase and slab (absent when a phase has no frame).
    #[serde(skip_serializing_if = "Option::is_none")]
    nematic_profile: Option<order::NematicProfile>,
    /// The caging criterion on set-Voronoi cells (absent when no frame of a caging period was
    /// analysed).
    #[serde(skip_serializing_if = "Option::is_none")]
    caging: Option<RodCaging>,
    frames: Vec<RodFrame>,
}

/// Analyses a rod dump whose first frame (already read, lengths in m, at time `t0`) is `first`.
pub fn run<E: std::fmt::Display>(
    args: &Args,
    files: &[PathBuf],
    shape: RodShape,
    first: DumpFrame,
    t0: f64,
    rest: impl Iterator<Item = Result<DumpFrame, E>>,
) -> anyhow::Result<ExitCode> {
    if let Some(p) = &args.per_particle {
        return Err(bad_input(format!(
            "--per-particle {}: the per-bead Voronoi table has no rod form; drop --per-particle for a rod dump",
            p.display()
        )));
    }
    if !(args.surface_spacing > 0.0 && args.surface_spacing <= 1.0) {
        return Err(bad_input(format!(
            "--surface-spacing {}: allowed 0 < f ≤ 1 (a fraction of the rod radius); use 0.5, or 0.25 for finer cells",
            args.surface_spacing
        )));
    }
    if args.caging_every == 0 {
        return Err(bad_input(
            "--caging-every 0: allowed 1 or more (periods); use 1 to build the cells on every analysed period",
        ));
    }
    let spacing = args.surface_spacing * shape.radius_m;
    // Per phase: the sum of the caged shares and their count; the largest share of one frame.
    let mut caged_sum = vec![0.0; args.frames_per_period];
    let mut caged_n = vec![0usize; args.frames_per_period];
    let mut caged_frame_max = f64::NEG_INFINITY;
    let rod = Spherocylinder {
        radius: shape.radius_m,
        length: shape.length_m,
    };
    let mass = rod.mass(args.density);
    let n = first.len();
    // The transient ends at transient_periods / F (within the frame-grid tolerance).
    let t_start = (args.transient_periods as f64
        - args.phase_tolerance / args.frames_per_period as f64)
        / args.frequency_hz;
    let (mut read, mut skipped) = (1usize, 0usize);
    let mut frames = Vec::new();
    let fpp = args.frames_per_period;
    let cell = [args.cell_x_mm, args.cell_y_mm, args.cell_z_mm].map(granclust_cell::mm_to_m);
    let mut ks = granclust_dataset::rods::ProfileKs::new(
        fpp,
        &granclust_analysis::CriteriaConfig {
            slices: args.slices,
            alpha: args.alpha,
            ..Default::default()
        },
    );
    let mut nematic = order::NematicAccumulator::new(fpp, order::NEMATIC_SLABS);
    let mut add = |d: &DumpFrame, t: f64| -> anyhow::Result<()> {
        if d.len() != n {
            return Err(bad_input(format!(
                "{}: frame {} (TIMESTEP {}) has {} rods, the first frame {n}: analyze needs the same rods in every frame",
                d.file,
                d.index_in_file,
                d.timestep,
                d.len()
            )));
        }
        if t < t_start {
            skipped += 1;
            return Ok(());
        }
        let q = d.orientation.as_ref().ok_or_else(|| {
            bad_input(format!(
                "{}: frame {} (TIMESTEP {}) has no quatw quati quatj quatk columns, the first frame has",
                d.file, d.index_in_file, d.timestep
            ))
        })?;
        let axes: Vec<DVec3> = (0..n)
            .map(|i| order::axis(DQuat::from_xyzw(q[1][i], q[2][i], q[3][i], q[0][i]).normalize()))
            .collect();
        // The frame's place on the phase grid, as for beads: n = round(t F frames).
        let at = t * args.frequency_hz * fpp as f64;
        let slot = at.round();
        if (at - slot).abs() > args.phase_tolerance {
            return Err(bad_input(format!(
                "{}: frame {} (TIMESTEP {}): t = {t} s is {:.4} frame intervals away from the frame grid (allowed: {}); \
                 frames must be taken every 1/(F × frames) = {:.6e} s: check --frequency-hz, --frames-per-period and \
                 --timestep, or raise --phase-tolerance",
                d.file,
                d.index_in_file,
                d.timestep,
                (at - slot).abs(),
                args.phase_tolerance,
                1.0 / (args.frequency_hz * fpp as f64)
            )));
        }
        let (x_lo, x_hi) = granclust_cell::piston::positions(
            cell[0],
            granclust_cell::mm_to_m(args.amplitude_mm),
            args.frequency_hz,
            granclust_cell::pi_to_rad(args.phase_pi),
            t,
        );
        let phase = (slot as u64 % fpp as u64) as usize;
        let period = (slot as u64 / fpp as u64).saturating_sub(args.transient_periods as u64);
        let half = 0.5 * shape.length_m;
        let ends: Vec<(DVec3, DVec3)> = (0..n)
            .map(|i| {
                let c = DVec3::new(d.x[i], d.y[i], d.z[i]);
                (c - half * axes[i], c + half * axes[i])
            })
            .collect();
        let centres: Vec<DVec3> = (0..n).map(|i| DVec3::new(d.x[i], d.y[i], d.z[i])).collect();
        nematic.add(phase, &centres, &axes, (x_lo, x_hi));
        ks.add(
            phase,
            &ends,
            shape.radius_m,
            (x_lo, x_hi),
            (-0.5 * cell[0], 0.5 * cell[0]),
        );
        let caged_share = if period.is_multiple_of(args.caging_every as u64) {
            let walls = [
                x_lo,
                x_hi,
                -0.5 * cell[1],
                0.5 * cell[1],
                -0.5 * cell[2],
                0.5 * cell[2],
            ];
            let packing = granclust_dataset::rods::set_voronoi_packing(
                t,
                &ends,
                shape.radius_m,
                walls,
                spacing,
            )
            .map_err(|e| {
                bad_input(format!(
                    "{}: frame {} (TIMESTEP {}): the set-Voronoi cells failed: {e}",
                    d.file, d.index_in_file, d.timestep
                ))
            })?;
            let share = granclust_dataset::rods::caged_share(&packing, args.caged_threshold);
            caged_sum[phase] += share;
            caged_n[phase] += 1;
            caged_frame_max = caged_frame_max.max(share);
            Some(share)
        } else {
            None
        };
        let translational_energy = d.velocity.as_ref().map(|v| {
            0.5 * mass
                * (0..n)
                    .map(|i| v[0][i] * v[0][i] + v[1][i] * v[1][i] + v[2][i] * v[2][i])
                    .sum::<f64>()
        });
        frames.push(RodFrame {
            time_s: t,
            nematic_order: order::nematic(&axes),
            order_along_drive: order::along_drive(&axes),
            translational_energy,
            caged_share,
        });
        Ok(())
    };
    add(&first, t0)?;
    for item in rest {
        let mut d = item.map_err(bad_input)?;
        read += 1;
        let t = frame_time(args, &d)?;
        scale_lengths(&mut d, args.length_unit_m);
        add(&d, t)?;
    }
    if frames.is_empty() {
        return Err(bad_input(format!(
            "{}: no frame to analyse ({read} frames read, all in the {} transient periods)",
            args.file, args.transient_periods
        )));
    }
    let mean = |f: fn(&RodFrame) -> f64| frames.iter().map(f).sum::<f64>() / frames.len() as f64;
    let (s_mean, p2_mean) = (mean(|f| f.nematic_order), mean(|f| f.order_along_drive));
    let last = frames.last().expect("at least one frame");
    println!(
        "{}: {n} rods of ℓ = {:.4} (d = {:.4} mm, L = {:.4} mm), {} frames analysed ({skipped} transient)",
        args.file,
        shape.aspect_ratio,
        2e3 * shape.radius_m,
        1e3 * shape.length_m,
        frames.len()
    );
    println!(
        "  nematic order S: mean {s_mean:.4}, last {:.4};  ⟨P2(u·x)⟩: mean {p2_mean:+.4}, last {:+.4}",
        last.nematic_order, last.order_along_drive
    );
    if let Some(e) = last.translational_energy {
        println!("  translational energy, last frame: {e:.4e} J");
    }
    let ks = ks.finish();
    let nematic_profile = nematic.finish();
    if let Some(p) = &nematic_profile {
        println!(
            "  nematic order in the slab with the most rods (of {} across the gap), mean over phases: S = {:.4}",
            p.slabs, p.s_densest
        );
    }
    match &ks {
        Some(k) => println!(
            "  KS of the rods' packing profile: δmin = {:+.4} at ψ = {:.0}° → {};  fixed window {:+.4};  frame-wise {:+.4}",
            k.delta_min,
            k.delta_min_phase.to_degrees(),
            k.state_ks,
            k.delta_min_fixed,
            k.delta_min_frame
        ),
        None => println!(
            "  no KS δmin: some of the {fpp} phases have no analysed frame (dump every frame, or give --frames-per-period as dumped)"
        ),
    }
    let built: usize = caged_n.iter().sum();
    let caging = (built > 0).then(|| {
        let (phase, phi) = caged_sum
            .iter()
            .zip(&caged_n)
            .map(|(s, &k)| {
                if k > 0 {
                    s / k as f64
                } else {
                    f64::NEG_INFINITY
                }
            })
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |b, (p, v)| if v > b.1 { (p, v) } else { b },
            );
        RodCaging {
            phi_caged: phi,
            phi_caged_phase: std::f64::consts::TAU * phase as f64 / fpp as f64,
            phi_caged_frame: caged_frame_max,
            state_caging: if phi > args.phi_caged_threshold {
                "cluster"
            } else {
                "gas"
            }
            .into(),
            surface_spacing_m: spacing,
            frames: built,
        }
    });
    match &caging {
        Some(c) => println!(
            "  caging (set-Voronoi, surface spacing {:.3} mm, {} frames): φcaged = {:.4} at ψ = {:.0}° → {};  frame-wise {:.4}",
            1e3 * c.surface_spacing_m,
            c.frames,
            c.phi_caged,
            c.phi_caged_phase.to_degrees(),
            c.state_caging,
            c.phi_caged_frame
        ),
        None => {
            println!("  no φcaged: no analysed frame falls on a caging period (--caging-every)")
        }
    }
    if let Some(path) = &args.out {
        let record = RodRecord {
            granclust_version: granclust_dataset::run::VERSION,
            input: args,
            files: files.iter().map(|p| p.display().to_string()).collect(),
            frames_read: read,
            frames_skipped_transient: skipped,
            rods: n,
            shape,
            nematic_order_mean: s_mean,
            order_along_drive_mean: p2_mean,
            ks,
            nematic_profile,
            caging,
            frames,
        };
        let mut text = serde_json::to_string_pretty(&record)?;
        text.push('\n');
        write_atomically(path, text.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}
