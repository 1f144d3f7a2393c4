//! The x86-64-v3 build on an older CPU (emulated by qemu's user mode, `qemu-x86_64 -cpu
//! Nehalem`: SSE4.2, no AVX): a clear error and exit code 2, not an illegal instruction.

use std::process::Command;

/// Runs the binary under qemu with CPU model `cpu`; None when qemu is not installed (then
/// the test is skipped, unless `GRANCLUST_REQUIRE_QEMU` is set, as `.ci/run` does).
fn under_qemu(cpu: &str) -> Option<std::process::Output> {
    match Command::new("qemu-x86_64")
        .args(["-cpu", cpu, env!("CARGO_BIN_EXE_granclust"), "--version"])
        .output()
    {
        Ok(out) => Some(out),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            assert!(
                std::env::var_os("GRANCLUST_REQUIRE_QEMU").is_none(),
                "qemu-x86_64 is required here (GRANCLUST_REQUIRE_QEMU): apt-get install qemu-user"
            );
            eprintln!("skipped: qemu-x86_64 is not installed (apt-get install qemu-user)");
            None
        }
        Err(e) => panic!("qemu-x86_64: {e}"),
    }
}

#[test]
fn an_older_cpu_gets_the_rebuild_command_and_exit_code_2() {
    if !cfg!(all(target_arch = "x86_64", target_feature = "avx2")) {
        return; // a baseline build runs on any x86-64 CPU: nothing to refuse
    }
    let Some(old) = under_qemu("Nehalem") else {
        return;
    };
    let stderr = String::from_utf8_lossy(&old.stderr);
    assert_eq!(old.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("x86-64-v3") && stderr.contains("-C target-cpu=native"),
        "{stderr}"
    );
    assert!(old.stdout.is_empty());
    // A CPU with the features (Haswell, the first x86-64-v3 one) runs it.
    let new = under_qemu("Haswell").expect("qemu was found above");
    assert!(
        new.status.success() && String::from_utf8_lossy(&new.stdout).starts_with("granclust "),
        "{}",
        String::from_utf8_lossy(&new.stderr)
    );
}
