//! End-to-end tests of the `granclust` binary, run in temporary folders.

mod bench;
mod cpu;
mod shipped;
mod simulate;
mod study;
mod sweep;

/// Runs a command to its end and returns its output; a failed run fails the test with its stderr.
pub fn succeed(command: &mut std::process::Command) -> std::process::Output {
    let output = command.output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}
