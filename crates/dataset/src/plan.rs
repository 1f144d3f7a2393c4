//! The plan of a sweep: every point of a grid with its index, seed and config,
//! written once into the sweep folder as `DIR/plan.json`.
//!
//! Planning again into the same folder is idempotent: the same grid gives
//! "unchanged", a grid that only appends points (more replicas) extends the plan,
//! and any other difference is a [`SweepError::PlanMismatch`] — finished points
//! are never reinterpreted under another config.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::grid::{Grid, GridPoint};
use crate::store::{self, SweepError};

/// File name of the plan inside the sweep folder.
pub const PLAN_FILE: &str = "plan.json";
/// Format version of `plan.json`.
pub const PLAN_FORMAT: u32 = 1;

/// Every point of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Format version ([`PLAN_FORMAT`]).
    pub format: u32,
    /// Name of the grid.
    pub grid_name: String,
    /// Path of the grid file the plan was made from (as given).
    pub grid_path: String,
    /// The grid file's text, for provenance.
    pub grid_toml: String,
    /// Every point, `points[i].index == i`.
    pub points: Vec<GridPoint>,
}

/// What [`Plan::write`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlanWrite {
    /// No plan existed; it was written.
    Created,
    /// The folder already held the same plan.
    Unchanged,
    /// The new grid appends this many points to the existing plan.
    Extended(usize),
}

impl Plan {
    /// The plan of a validated grid; `grid_path` and `grid_toml` are kept for provenance.
    pub fn from_grid(grid: &Grid, grid_path: &str, grid_toml: &str) -> Self {
        Self {
            format: PLAN_FORMAT,
            grid_name: grid.spec.name.clone(),
            grid_path: grid_path.to_string(),
            grid_toml: grid_toml.to_string(),
            points: grid.points.clone(),
        }
    }

    /// Path of the plan file in `dir`.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join(PLAN_FILE)
    }

    /// Reads `DIR/plan.json`.
    pub fn read(dir: &Path) -> Result<Self, SweepError> {
        let path = Self::path(dir);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                SweepError::NoPlan(dir.to_path_buf())
            } else {
                SweepError::io(&path, e)
            }
        })?;
        let plan: Plan = serde_json::from_str(&text).map_err(|e| SweepError::CorruptPlan {
            path: path.clone(),
            message: e.to_string(),
        })?;
        if plan.format != PLAN_FORMAT {
            return Err(SweepError::CorruptPlan {
                path,
                message: format!(
                    "format {} but this granclust reads format {PLAN_FORMAT}",
                    plan.format
                ),
            });
        }
        if let Some((i, p)) = plan.points.iter().enumerate().find(|(i, p)| p.index != *i) {
            return Err(SweepError::CorruptPlan {
                path,
                message: format!("point #{i} has index {}", p.index),
            });
        }
        Ok(plan)
    }

    /// Writes the plan into `dir` (created if needed), atomically. An existing
    /// plan must be equal to this one or a prefix of it.
    pub fn write(&self, dir: &Path) -> Result<PlanWrite, SweepError> {
        std::fs::create_dir_all(store::points_dir(dir))
            .map_err(|e| SweepError::io(&store::points_dir(dir), e))?;
        let path = Self::path(dir);
        let outcome = if path.exists() {
            let old = Self::read(dir)?;
            if old.points.len() > self.points.len() {
                return Err(SweepError::PlanMismatch {
                    dir: dir.to_path_buf(),
                    message: format!(
                        "the folder's plan has {} points (grid {:?}) but the new grid has only {}",
                        old.points.len(),
                        old.grid_path,
                        self.points.len()
                    ),
                });
            }
            if let Some((a, b)) = old
                .points
                .iter()
                .zip(&self.points)
                .find(|(a, b)| !store::same_point(a, b))
            {
                return Err(SweepError::PlanMismatch {
                    dir: dir.to_path_buf(),
                    message: format!(
                        "point {} differs: the folder's plan (grid {:?}) has {}, the new grid has {}",
                        a.index,
                        old.grid_path,
                        store::describe(&a.config),
                        store::describe(&b.config)
                    ),
                });
            }
            if old.points.len() == self.points.len() {
                return Ok(PlanWrite::Unchanged);
            }
            PlanWrite::Extended(self.points.len() - old.points.len())
        } else {
            PlanWrite::Created
        };
        let json = serde_json::to_vec_pretty(self).map_err(|e| SweepError::io(&path, e.into()))?;
        granclust_cell::atomic::write(&path, &json, true)?;
        Ok(outcome)
    }
}

/// The state of every point of a sweep.
#[derive(Clone, Debug)]
pub struct Status {
    /// The plan.
    pub plan: Plan,
    /// One state per plan point.
    pub states: Vec<store::PointState>,
}

impl Status {
    /// Reads the state of every point of the sweep in `dir`.
    pub fn read(dir: &Path) -> Result<Self, SweepError> {
        let plan = Plan::read(dir)?;
        let states = plan
            .points
            .iter()
            .map(|p| store::point_state(dir, p))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self { plan, states })
    }

    /// Counts (done, running, failed, missing, corrupt).
    pub fn counts(&self) -> (usize, usize, usize, usize, usize) {
        let mut c = (0, 0, 0, 0, 0);
        for s in &self.states {
            match s {
                store::PointState::Done => c.0 += 1,
                store::PointState::Running(_) => c.1 += 1,
                store::PointState::Failed(_) => c.2 += 1,
                store::PointState::Missing { .. } => c.3 += 1,
                store::PointState::Corrupt(_) => c.4 += 1,
            }
        }
        c
    }
}
