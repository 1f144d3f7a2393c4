//! The sweep folder on disk and the state of each point.
//!
//! ```text
//! DIR/plan.json                 every point (index, seed, config)
//! DIR/points/NNNNN.json         a finished point: PointFile with the full run record
//! DIR/points/NNNNN.error.json   the last failure of a point (PointFailure)
//! DIR/points/NNNNN.lock         a point in progress: LockInfo (pid, host)
//! DIR/points/.NNNNN.json.*.tmp  a write in progress (ignored; removed by the next owner)
//! ```
//!
//! Finished points are written to a temporary file in the same folder and then
//! hard-linked into place without overwriting (`persist_noclobber`), so a point file
//! is either absent or complete, and never replaced. A lock is created the same way;
//! it is *stale* when it names a process of this host that no longer exists (a run
//! killed with `kill -9`), or a process of another host whose heartbeat (the lock's
//! modification time, refreshed every 30 s) is older than 10 minutes; the next run
//! takes a stale point over.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::grid::{GridError, GridPoint};
use crate::record::RunConfig;

/// Sub-folder of the sweep folder that holds the point files.
pub const POINTS_DIR: &str = "points";
/// How often a running point refreshes its lock's modification time.
pub const LOCK_HEARTBEAT: std::time::Duration = std::time::Duration::from_secs(30);
/// A lock of another host whose heartbeat is older than this is stale (its node
/// died or its Slurm task was killed); locks of this host are checked by pid.
pub const LOCK_STALE_AFTER: std::time::Duration = std::time::Duration::from_secs(600);
/// Relative tolerance when a point file's config is compared to the plan.
const CONFIG_TOLERANCE: f64 = 1e-12;

/// Why a sweep command failed.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The grid is invalid.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// DIR has no plan.
    #[error("{} has no plan.json: run `granclust sweep plan --grid GRID.toml --dir {}` first", .0.display(), .0.display())]
    NoPlan(PathBuf),
    /// plan.json cannot be read.
    #[error("corrupt plan {}: {message}; restore it or plan into a new folder", path.display())]
    CorruptPlan { path: PathBuf, message: String },
    /// The folder's plan does not match the grid (or a point file the plan).
    #[error("the plan in {} does not match: {message}; use a new --dir, or restore the grid the folder was planned from", dir.display())]
    PlanMismatch { dir: PathBuf, message: String },
    /// A finished point file cannot be read or does not match the plan.
    #[error("corrupt point file {}: {message}; it was left untouched: move it away to rerun that point", path.display())]
    CorruptPoint { path: PathBuf, message: String },
    /// `--index` / `--shard` out of range.
    #[error("{0}")]
    BadSelection(String),
    /// Any other invalid option.
    #[error("{0}")]
    BadOption(String),
    /// A file operation failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl From<granclust_cell::atomic::WriteError> for SweepError {
    fn from(e: granclust_cell::atomic::WriteError) -> Self {
        Self::io(&e.path, e.source)
    }
}

impl SweepError {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Whether the error is the user's input (exit code 2) rather than a failure.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, Self::Io { .. })
    }
}

/// A finished point: its place in the plan and the full run record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointFile {
    /// Plan index.
    pub index: usize,
    /// Grid index (see `grid`).
    pub grid_index: usize,
    /// Replica number at the grid point.
    pub replica: u32,
    /// The run record (a `RunRecord` as JSON; must carry `config`).
    pub record: serde_json::Value,
}

/// The last failure of a point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointFailure {
    /// Plan index.
    pub index: usize,
    /// The error, with its chain.
    pub error: String,
    /// Host that ran it.
    pub host: String,
    /// Process id that ran it.
    pub pid: u32,
    /// When it failed (seconds since the Unix epoch).
    pub unix_time: u64,
    /// The config that failed.
    pub config: RunConfig,
}

/// Who holds a point in progress.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LockInfo {
    /// Process id.
    pub pid: u32,
    /// Host name.
    pub host: String,
    /// When the point was started (seconds since the Unix epoch).
    pub unix_time: u64,
}

/// `DIR/points`.
pub fn points_dir(dir: &Path) -> PathBuf {
    dir.join(POINTS_DIR)
}

/// `DIR/points/NNNNN.json`.
pub fn point_path(dir: &Path, index: usize) -> PathBuf {
    points_dir(dir).join(format!("{index:05}.json"))
}

/// `DIR/points/NNNNN.error.json`.
pub fn error_path(dir: &Path, index: usize) -> PathBuf {
    points_dir(dir).join(format!("{index:05}.error.json"))
}

/// `DIR/points/NNNNN.lock`.
pub fn lock_path(dir: &Path, index: usize) -> PathBuf {
    points_dir(dir).join(format!("{index:05}.lock"))
}

/// Seconds since the Unix epoch.
pub fn unix_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// This machine's host name (`/proc/sys/kernel/hostname`, `$HOSTNAME`, or "unknown").
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

/// Whether process `pid` runs on this host: `/proc/PID/stat` exists and is not a
/// zombie (a killed process that nobody reaped, as in a container without init);
/// without `/proc`, `kill -0`.
pub fn pid_alive(pid: u32) -> bool {
    if Path::new("/proc/self").exists() {
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
            return false;
        };
        // "PID (COMM) STATE ...": COMM may hold spaces and parentheses.
        let state = stat
            .rfind(')')
            .and_then(|i| stat[i + 1..].split_whitespace().next());
        return !matches!(state, Some("Z" | "X" | "x"));
    }
    std::process::Command::new("kill")
        .args(["-0", &pid.to_string()])
        .stderr(std::process::Stdio::null())
        .status()
        .map_or(true, |s| s.success())
}

/// Removes the leftover temp files of point `index`, its lock's included (call only
/// while holding its lock).
pub fn remove_temp_files(dir: &Path, index: usize) {
    // A killed run may leave the temp file of a lock too: a process racing for
    // the lock right now gets `NotFound` from its link and backs off (see `try_lock`).
    let prefixes = [
        format!(".{index:05}.json."),
        format!(".{index:05}.error.json."),
        format!(".{index:05}.lock."),
    ];
    if let Ok(entries) = std::fs::read_dir(points_dir(dir)) {
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            if prefixes.iter().any(|p| name.starts_with(p)) && name.ends_with(".tmp") {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
}

/// A held point lock; dropping it removes the lock file.
#[derive(Debug)]
pub struct PointLock {
    path: PathBuf,
}

impl PointLock {
    /// Marks the lock as alive (sets its modification time to now); see
    /// [`LOCK_HEARTBEAT`] and [`LOCK_STALE_AFTER`].
    pub fn touch(&self) {
        if let Ok(f) = std::fs::OpenOptions::new().append(true).open(&self.path) {
            let _ = f.set_modified(std::time::SystemTime::now());
        }
    }
}

impl Drop for PointLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// What is in a lock file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LockState {
    /// No lock.
    Free,
    /// Held by a live process (or one on another host, which cannot be checked).
    Held(LockInfo),
    /// Held by a process of this host that is gone, or unreadable.
    Stale(Option<LockInfo>),
}

/// Reads the lock of point `index`.
pub fn lock_state(dir: &Path, index: usize) -> LockState {
    let path = lock_path(dir, index);
    match std::fs::read_to_string(&path) {
        Err(_) => LockState::Free,
        Ok(text) => match serde_json::from_str::<LockInfo>(&text) {
            Err(_) => LockState::Stale(None),
            Ok(info) => {
                let alive = if info.host == host_name() {
                    pid_alive(info.pid)
                } else {
                    // Another host (a cluster node): alive while its heartbeat is fresh.
                    std::fs::metadata(&path)
                        .and_then(|m| m.modified())
                        .ok()
                        .and_then(|t| t.elapsed().ok())
                        .is_none_or(|age| age < LOCK_STALE_AFTER)
                };
                if alive {
                    LockState::Held(info)
                } else {
                    LockState::Stale(Some(info))
                }
            }
        },
    }
}

/// Takes the lock of point `index`, taking over a stale one; `None` if another
/// live process holds it.
pub fn try_lock(dir: &Path, index: usize) -> Result<Option<PointLock>, SweepError> {
    let path = lock_path(dir, index);
    let info = LockInfo {
        pid: std::process::id(),
        host: host_name(),
        unix_time: unix_now(),
    };
    let json = serde_json::to_vec(&info).map_err(|e| SweepError::io(&path, e.into()))?;
    // A plan whose points/ folder was removed (or copied without it) still runs: without
    // the folder every lock write would fail with NotFound and read as "taken".
    let points = points_dir(dir);
    std::fs::create_dir_all(&points).map_err(|e| SweepError::io(&points, e))?;
    for _ in 0..2 {
        match granclust_cell::atomic::write(&path, &json, false).map_err(SweepError::from) {
            Ok(()) => return Ok(Some(PointLock { path })),
            Err(SweepError::Io { source, .. })
                if source.kind() == std::io::ErrorKind::AlreadyExists =>
            {
                match lock_state(dir, index) {
                    LockState::Held(_) => return Ok(None),
                    LockState::Stale(_) => {
                        let _ = std::fs::remove_file(&path);
                    }
                    LockState::Free => {}
                }
            }
            // Our temp file was removed by the lock's holder cleaning up: it is taken.
            Err(SweepError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
                return Ok(None);
            }
            Err(e) => return Err(e),
        }
    }
    Ok(None)
}

/// Reads and checks the finished point `index` against the plan; `Ok(None)` if absent.
pub fn read_point(dir: &Path, plan_point: &GridPoint) -> Result<Option<PointFile>, SweepError> {
    let path = point_path(dir, plan_point.index);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(SweepError::io(&path, e)),
    };
    let corrupt = |message: String| SweepError::CorruptPoint {
        path: path.clone(),
        message,
    };
    let point: PointFile =
        serde_json::from_str(&text).map_err(|e| corrupt(format!("not a point file ({e})")))?;
    if point.index != plan_point.index {
        return Err(corrupt(format!(
            "it holds point {} but its name says {}",
            point.index, plan_point.index
        )));
    }
    check_record(&point.record, plan_point).map_err(corrupt)?;
    Ok(Some(point))
}

/// Checks that a run record carries the plan point's config.
pub fn check_record(record: &serde_json::Value, plan_point: &GridPoint) -> Result<(), String> {
    let Some(config) = record.get("config") else {
        return Err("the record has no `config`".into());
    };
    let planned = serde_json::to_value(&plan_point.config).map_err(|e| e.to_string())?;
    if !same_json(config, &planned) {
        return Err(format!(
            "its config does not match the plan's point {}: record {}, plan {}",
            plan_point.index, config, planned
        ));
    }
    Ok(())
}

/// Two plan points are the same run (floats compared to 1e-12 relative).
pub fn same_point(a: &GridPoint, b: &GridPoint) -> bool {
    a.index == b.index
        && a.grid_index == b.grid_index
        && a.replica == b.replica
        && match (
            serde_json::to_value(&a.config),
            serde_json::to_value(&b.config),
        ) {
            (Ok(x), Ok(y)) => same_json(&x, &y),
            _ => false,
        }
}

/// One-line description of a config, for messages.
pub fn describe(c: &RunConfig) -> String {
    format!(
        "N = {}, A = {} mm, θ/π = {}, seed {}, periods {}/{} transient, {} frames/period",
        c.n_particles,
        c.amplitude_mm,
        c.phase_shift_pi,
        c.seed,
        c.periods,
        c.transient,
        c.frames_per_period
    )
}

/// JSON equality with floats compared to [`CONFIG_TOLERANCE`] relative.
fn same_json(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            if let (Some(x), Some(y)) = (x.as_u64(), y.as_u64()) {
                return x == y;
            }
            match (x.as_f64(), y.as_f64()) {
                (Some(x), Some(y)) => {
                    (x - y).abs() <= CONFIG_TOLERANCE * x.abs().max(y.abs()).max(f64::MIN_POSITIVE)
                }
                _ => false,
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| same_json(a, b))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| same_json(v, w)))
        }
        _ => a == b,
    }
}

/// The state of one point.
#[derive(Clone, Debug, PartialEq)]
pub enum PointState {
    /// Finished.
    Done,
    /// In progress (live lock).
    Running(LockInfo),
    /// Last attempt failed.
    Failed(Box<PointFailure>),
    /// Not run yet; `interrupted` when a stale lock shows a killed attempt.
    Missing { interrupted: bool },
    /// The point file is corrupt or does not match the plan.
    Corrupt(String),
}

/// The state of one plan point.
pub fn point_state(dir: &Path, p: &GridPoint) -> Result<PointState, SweepError> {
    match read_point(dir, p) {
        Ok(Some(_)) => return Ok(PointState::Done),
        Ok(None) => {}
        Err(SweepError::CorruptPoint { message, .. }) => return Ok(PointState::Corrupt(message)),
        Err(e) => return Err(e),
    }
    let lock = lock_state(dir, p.index);
    if let LockState::Held(info) = lock {
        return Ok(PointState::Running(info));
    }
    if let Ok(text) = std::fs::read_to_string(error_path(dir, p.index)) {
        let failure =
            serde_json::from_str::<PointFailure>(&text).unwrap_or_else(|e| PointFailure {
                index: p.index,
                error: format!("(unreadable error file: {e})"),
                host: String::new(),
                pid: 0,
                unix_time: 0,
                config: p.config.clone(),
            });
        return Ok(PointState::Failed(Box::new(failure)));
    }
    Ok(PointState::Missing {
        interrupted: matches!(lock, LockState::Stale(_)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exited_but_unreaped_process_counts_as_dead() {
        assert!(pid_alive(std::process::id()));
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        // Not reaped yet: a zombie until `wait`. Poll until it has exited.
        let mut dead = false;
        for _ in 0..1000 {
            if !pid_alive(pid) {
                dead = true;
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        assert!(dead, "pid {pid} still counted alive after it exited");
        child.wait().unwrap();
        assert!(!pid_alive(pid));
    }

    #[test]
    fn a_lock_is_taken_when_the_points_folder_is_missing() {
        let dir = tempfile::tempdir().unwrap();
        let lock = try_lock(dir.path(), 3).unwrap();
        assert!(lock.is_some(), "a free point must be lockable");
        assert!(matches!(lock_state(dir.path(), 3), LockState::Held(_)));
        drop(lock);
        assert_eq!(lock_state(dir.path(), 3), LockState::Free);
    }

    #[cfg(unix)]
    #[test]
    fn atomic_writes_are_readable_by_others_like_any_output() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("dataset.csv");
        granclust_cell::atomic::write(&path, b"a,b\n", true).unwrap();
        let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o644, "mode {mode:o}");
    }
}
