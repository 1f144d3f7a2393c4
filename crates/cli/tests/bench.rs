//! `granclust bench`: the throughput record and the state of the machine beside it.

use std::process::Command;

fn granclust() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granclust"))
}

#[test]
fn bench_json_gives_the_throughput_and_the_machines_cpu_shares() {
    let output = crate::succeed(granclust().args([
        "bench",
        "--particles",
        "300",
        "--periods",
        "0.05",
        "--threads",
        "1",
        "--json",
    ]));
    let text = String::from_utf8_lossy(&output.stdout);
    let record: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    assert_eq!(record["n_particles"], 300);
    let steps = record["steps"].as_f64().unwrap();
    let wall = record["wall_seconds"].as_f64().unwrap();
    let rate = record["particle_steps_per_second"].as_f64().unwrap();
    assert!(steps >= 1.0 && wall > 0.0);
    assert!(
        (rate - 300.0 * steps / wall).abs() <= 1e-9 * rate,
        "{record}"
    );
    // On Linux the shares come from /proc/stat and add up to 100 %; a measurement shorter
    // than a clock tick has none (null).
    if std::path::Path::new("/proc/stat").exists() {
        let cpu = &record["host_cpu_percent"];
        if !cpu.is_null() {
            crate::assert_cpu_shares(cpu);
        }
    }
}

#[test]
fn bench_refuses_a_non_positive_number_of_periods() {
    let output = granclust()
        .args(["bench", "--periods", "0"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let err = String::from_utf8_lossy(&output.stderr);
    assert!(err.contains("--periods 0") && err.contains("> 0"), "{err}");
}

#[test]
fn bench_state_measures_the_state_that_save_state_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("state.txt");
    crate::succeed(granclust().args([
        "bench",
        "--particles",
        "300",
        "--periods",
        "0.02",
        "--threads",
        "1",
        "--json",
        "--save-state",
        state.to_str().unwrap(),
    ]));
    let text = std::fs::read_to_string(&state).unwrap();
    assert!(
        text.starts_with("granclust-state 1\nparticles 300\n"),
        "{text:.40}"
    );
    let output = crate::succeed(granclust().args([
        "bench",
        "--state",
        state.to_str().unwrap(),
        "--warmup-steps",
        "5",
        "--periods",
        "0.02",
        "--threads",
        "1",
        "--json",
    ]));
    let record: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&output.stdout).trim()).unwrap();
    assert_eq!(record["n_particles"], 300);
    assert_eq!(record["from"], state.to_str().unwrap());
    assert!(record["particle_steps_per_second"].as_f64().unwrap() > 0.0);
}

#[test]
fn bench_state_refuses_a_file_that_is_not_a_state_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.txt");
    std::fs::write(&bad, "1 2 3 4 5 6 7 8 9\n").unwrap();
    let output = granclust()
        .args(["bench", "--state", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let err = String::from_utf8_lossy(&output.stderr);
    assert!(
        err.contains("line 1") && err.contains("granclust-state 1"),
        "{err}"
    );
}
