//! The machine's CPU accounting over a measurement (Linux `/proc/stat`), recorded beside
//! a run's cost and a bench's throughput. On a virtual machine the host may take CPU
//! time from it (steal), and a thread that waits at a join for a stalled one shows up as
//! idle time: both explain a slow run without any change in the code.

use serde::{Deserialize, Serialize};

/// The machine's CPU time so far, all CPUs together: user, nice, system, idle, iowait,
/// irq, softirq and steal, in clock ticks (the first line of `/proc/stat`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CpuTicks([u64; 8]);

impl CpuTicks {
    /// Reads `/proc/stat`; None where it does not exist or cannot be parsed.
    pub fn now() -> Option<CpuTicks> {
        let text = std::fs::read_to_string("/proc/stat").ok()?;
        CpuTicks::parse(text.lines().next()?)
    }

    /// Parses the aggregate `cpu` line of `/proc/stat`.
    pub fn parse(line: &str) -> Option<CpuTicks> {
        let mut fields = line.split_whitespace();
        if fields.next()? != "cpu" {
            return None;
        }
        let mut t = [0u64; 8];
        for v in &mut t {
            *v = fields.next()?.parse().ok()?;
        }
        Some(CpuTicks(t))
    }
}

/// How the machine's CPU time between two readings was spent, in % of all of it: busy
/// (user, nice, system, irq, softirq), idle (with iowait) and steal (taken by the
/// hypervisor).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HostCpu {
    pub busy: f64,
    pub idle: f64,
    pub steal: f64,
}

impl HostCpu {
    /// The shares between `before` and `after`; None when no tick passed.
    pub fn between(before: CpuTicks, after: CpuTicks) -> Option<HostCpu> {
        let d: Vec<f64> = before
            .0
            .iter()
            .zip(&after.0)
            .map(|(a, b)| b.saturating_sub(*a) as f64)
            .collect();
        let total: f64 = d.iter().sum();
        (total > 0.0).then(|| HostCpu {
            busy: 100.0 * (d[0] + d[1] + d[2] + d[5] + d[6]) / total,
            idle: 100.0 * (d[3] + d[4]) / total,
            steal: 100.0 * d[7] / total,
        })
    }

    /// The shares since `before` (None without `/proc/stat`).
    pub fn since(before: Option<CpuTicks>) -> Option<HostCpu> {
        HostCpu::between(before?, CpuTicks::now()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_line_gives_its_first_eight_counters() {
        let line = "cpu  476322 0 57144 299858 1559 0 514 30343 0 0";
        assert_eq!(
            CpuTicks::parse(line),
            Some(CpuTicks([476322, 0, 57144, 299858, 1559, 0, 514, 30343]))
        );
        assert_eq!(CpuTicks::parse("cpu0 1 2 3 4 5 6 7 8"), None);
        assert_eq!(CpuTicks::parse("cpu 1 2 3"), None);
    }

    #[test]
    fn the_shares_split_the_ticks_between_two_readings() {
        let before = CpuTicks([100, 0, 10, 50, 0, 0, 0, 5]);
        // 60 user, 10 system, 20 idle, 10 steal: 100 ticks.
        let after = CpuTicks([160, 0, 20, 70, 0, 0, 0, 15]);
        let s = HostCpu::between(before, after).unwrap();
        assert_eq!((s.busy, s.idle, s.steal), (70.0, 20.0, 10.0));
        assert_eq!(HostCpu::between(after, after), None);
    }
}
