//! `cyclictest` (Debian's rt-tests): the machine's own wake-up latency at the loop's rate, as
//! the yardstick for ours. Its histogram (`-h`) is parsed and its percentiles computed exactly
//! as ours are ([`super::stats::histogram_quantile_us`]).

use super::stats::histogram_quantile_us;
use std::process::{Child, Command, Stdio};

/// What one cyclictest run measured.
#[derive(Clone, Debug, PartialEq)]
pub struct CyclictestResult {
    /// `counts[i]`: wake-ups late by [i, i+1) µs.
    pub counts: Vec<u64>,
    pub overflows: u64,
    pub total: u64,
    pub min_us: Option<f64>,
    pub avg_us: Option<f64>,
    pub max_us: f64,
}

impl CyclictestResult {
    pub fn quantile_us(&self, q: f64) -> Option<f64> {
        histogram_quantile_us(&self.counts, self.overflows, self.max_us, q)
    }
}

/// How to run it.
#[derive(Clone, Copy, Debug)]
pub struct CyclictestRun {
    pub interval_us: u64,
    pub loops: u64,
    pub priority: i32,
    pub histogram_max_us: u64,
}

/// True when `cyclictest` is on the PATH.
pub fn available() -> bool {
    Command::new("cyclictest")
        .arg("--help")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok()
}

/// Starts `cyclictest -m -q -t1 -p<prio> -i <interval> -l <loops> -h <max>` (one thread,
/// absolute timers on CLOCK_MONOTONIC, like our loop).
pub fn spawn(run: &CyclictestRun) -> Result<Child, String> {
    Command::new("cyclictest")
        .args(["-m", "-q", "-t1"])
        .arg(format!("-p{}", run.priority))
        .args(["-i", &run.interval_us.to_string()])
        .args(["-l", &run.loops.to_string()])
        .args(["-h", &run.histogram_max_us.to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start cyclictest: {e}"))
}

/// Waits for a run started by [`spawn`] and parses its histogram.
pub fn finish(child: Child) -> Result<CyclictestResult, String> {
    let out = child
        .wait_with_output()
        .map_err(|e| format!("cyclictest did not finish: {e}"))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        return Err(format!(
            "cyclictest exited with {}: {}",
            out.status,
            stderr.trim()
        ));
    }
    parse_histogram(&stdout)
}

fn header_number(line: &str, name: &str) -> Option<f64> {
    let rest = line.strip_prefix('#')?.trim_start().strip_prefix(name)?;
    rest.trim_start_matches(':')
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Parses cyclictest's `-h` output: lines `BUCKET COUNT [COUNT...]` (one count per thread,
/// summed) and `# Total:`, `# Min Latencies:`, `# Avg Latencies:`, `# Max Latencies:`,
/// `# Histogram Overflows:` footers.
pub fn parse_histogram(text: &str) -> Result<CyclictestResult, String> {
    let mut counts: Vec<u64> = Vec::new();
    let (mut overflows, mut total) = (0u64, None);
    let (mut min_us, mut avg_us, mut max_us) = (None, None, None);
    for line in text.lines().map(str::trim) {
        if line.starts_with('#') {
            let sum = |name| -> Option<f64> {
                let rest = line.strip_prefix('#')?.trim_start().strip_prefix(name)?;
                let fields = rest.trim_start_matches(':').split_whitespace();
                let values: Vec<f64> = fields.map_while(|f| f.parse().ok()).collect();
                (!values.is_empty()).then(|| values.iter().sum())
            };
            let largest = |name| -> Option<f64> {
                let rest = line.strip_prefix('#')?.trim_start().strip_prefix(name)?;
                let fields = rest.trim_start_matches(':').split_whitespace();
                fields.map_while(|f| f.parse::<f64>().ok()).reduce(f64::max)
            };
            total = total.or(sum("Total"));
            overflows += sum("Histogram Overflows").unwrap_or(0.0) as u64;
            min_us = min_us.or(header_number(line, "Min Latencies"));
            avg_us = avg_us.or(header_number(line, "Avg Latencies"));
            max_us = max_us.or(largest("Max Latencies"));
            continue;
        }
        let mut fields = line.split_whitespace();
        let Some(bucket) = fields.next().and_then(|f| f.parse::<usize>().ok()) else {
            continue;
        };
        let count: u64 = fields.filter_map(|f| f.parse::<u64>().ok()).sum();
        if counts.len() <= bucket {
            counts.resize(bucket + 1, 0);
        }
        counts[bucket] += count;
    }
    let in_range: u64 = counts.iter().sum();
    if in_range + overflows == 0 {
        return Err("cyclictest printed no histogram (no samples)".into());
    }
    let max_us = match max_us {
        Some(m) => m,
        None => counts
            .iter()
            .rposition(|&c| c > 0)
            .map_or(0.0, |b| (b + 1) as f64),
    };
    Ok(CyclictestResult {
        counts,
        overflows,
        total: total.map_or(in_range + overflows, |t| t as u64 + overflows),
        min_us,
        avg_us,
        max_us,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = "# /dev/cpu_dma_latency set to 0us\n# Histogram\n\
        000000 000000\n000001 000000\n000002 000003\n000003 000005\n000004 000001\n\
        000005 000000\n000006 000000\n000007 000000\n000008 000000\n000009 000000\n\
        # Total: 000000009\n# Min Latencies: 00002\n# Avg Latencies: 00003\n\
        # Max Latencies: 00031\n# Histogram Overflows: 00001\n\
        # Histogram Overflow at cycle number:\n# Thread 0: 00007\n";

    #[test]
    fn parses_buckets_footers_and_overflows() {
        let r = parse_histogram(SAMPLE).unwrap();
        assert_eq!(r.counts.len(), 10);
        assert_eq!(r.counts[2..5], [3, 5, 1]);
        assert_eq!((r.overflows, r.total), (1, 10));
        assert_eq!((r.min_us, r.avg_us, r.max_us), (Some(2.0), Some(3.0), 31.0));
        // Ranks: p50 = 5th of 10 -> bucket 3 -> upper edge 4 µs; p99 lands in the overflow.
        assert_eq!(r.quantile_us(0.5), Some(4.0));
        assert_eq!(r.quantile_us(0.3), Some(3.0));
        assert_eq!(r.quantile_us(0.99), Some(31.0));
    }

    #[test]
    fn sums_thread_columns_and_rejects_empty_output() {
        let two = "000001 000002 000003\n000002 000001 000000\n# Max Latencies: 00002 00001\n";
        let r = parse_histogram(two).unwrap();
        assert_eq!(r.counts, vec![0, 5, 1]);
        assert_eq!(r.max_us, 2.0);
        assert!(parse_histogram("# Histogram\n").is_err());
        assert!(parse_histogram("garbage\n").is_err());
    }
}
