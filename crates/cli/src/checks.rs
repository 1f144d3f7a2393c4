//! Checks every command makes before it starts work, as a class rather than flag by flag:
//! thread and job counts against the machine, output files and folders against the file
//! system (writable, and a file where a file is expected, a folder where a folder is), input
//! files that are folders. Each failure is [`BadInput`](crate::BadInput): exit code 2 at once,
//! with the value, the allowed range and the fix, instead of "cannot write" after a run of
//! minutes.

use std::path::Path;

use crate::error::bad_input;

/// Most threads (or jobs) per core a command accepts: beyond this a count is a typo, and
/// spawning it would stall the machine.
pub const THREADS_PER_CORE: usize = 4;

/// The cores of this machine (1 when unknown).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// A thread or job count `n` from `flag`: 1 to [`THREADS_PER_CORE`] × cores, or 0 where
/// `zero_means_all` (0 = all cores).
pub fn count(flag: &str, n: usize, zero_means_all: bool) -> anyhow::Result<()> {
    let max = THREADS_PER_CORE * cores();
    if (n == 0 && !zero_means_all) || n > max {
        let zero = if zero_means_all {
            " (0 = all cores)"
        } else {
            ""
        };
        return Err(bad_input(format!(
            "{flag} {n}: this machine has {} core(s); give 1 to {max}{zero}",
            cores()
        )));
    }
    Ok(())
}

/// An output file: not a folder, and its folder exists and takes a new file (checked by
/// creating and removing a temporary file there).
pub fn output_file(flag: &str, path: &Path) -> anyhow::Result<()> {
    if path.is_dir() {
        return Err(bad_input(format!(
            "{flag} {}: is a folder; give a file path, e.g. {}",
            path.display(),
            path.join("out.json").display()
        )));
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if dir.exists() && !dir.is_dir() {
        return Err(bad_input(format!(
            "{flag} {}: {} is a file, not a folder",
            path.display(),
            dir.display()
        )));
    }
    writable(flag, path, dir)
}

/// An output folder: not a file; created if missing, and it takes a new file.
pub fn output_dir(flag: &str, path: &Path) -> anyhow::Result<()> {
    if path.exists() && !path.is_dir() {
        return Err(bad_input(format!(
            "{flag} {}: is a file, not a folder; give a folder path (created if missing)",
            path.display()
        )));
    }
    if let Some(p) = path.ancestors().skip(1).find(|p| p.is_file()) {
        return Err(bad_input(format!(
            "{flag} {}: {} is a file, not a folder",
            path.display(),
            p.display()
        )));
    }
    std::fs::create_dir_all(path).map_err(|e| {
        bad_input(format!(
            "{flag} {}: cannot create the folder: {e}; give a folder you can write",
            path.display()
        ))
    })?;
    writable(flag, path, path)
}

fn writable(flag: &str, path: &Path, dir: &Path) -> anyhow::Result<()> {
    tempfile::NamedTempFile::new_in(dir).map(drop).map_err(|e| {
        bad_input(format!(
            "{flag} {}: cannot write in {}: {e}; does the folder exist and is it writable?",
            path.display(),
            dir.display()
        ))
    })
}

/// An input file: exists and is not a folder.
pub fn input_file(flag: &str, path: &Path) -> anyhow::Result<()> {
    if path.is_dir() {
        return Err(bad_input(format!(
            "{flag} {}: is a folder; give a file",
            path.display()
        )));
    }
    if !path.exists() {
        return Err(bad_input(format!(
            "{flag} {}: no such file",
            path.display()
        )));
    }
    Ok(())
}

/// An input folder: exists and is not a file.
pub fn input_dir(flag: &str, path: &Path) -> anyhow::Result<()> {
    if path.exists() && !path.is_dir() {
        return Err(bad_input(format!(
            "{flag} {}: is a file, not a folder",
            path.display()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_bounded_by_the_machine() {
        assert!(count("--threads", 0, true).is_ok());
        assert!(count("--jobs", 0, false).is_err());
        assert!(count("--threads", 1, false).is_ok());
        let err = count("--threads", 100_000, true).unwrap_err().to_string();
        assert!(
            err.contains("--threads 100000") && err.contains("core(s)"),
            "{err}"
        );
    }

    #[test]
    fn a_folder_for_a_file_and_a_file_for_a_folder_are_named() {
        let d = tempfile::tempdir().unwrap();
        let file = d.path().join("f");
        std::fs::write(&file, "x").unwrap();
        let e = output_file("--out", d.path()).unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
        let e = output_dir("--out", &file).unwrap_err().to_string();
        assert!(e.contains("is a file"), "{e}");
        let e = output_file("--out", &file.join("x.json"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("is a file, not a folder"), "{e}");
        assert!(output_file("--out", &d.path().join("new.json")).is_ok());
        assert!(output_dir("--out", &d.path().join("a/b")).is_ok());
        let e = input_file("--dataset", d.path()).unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
    }
}
