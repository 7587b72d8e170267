//! Figures with units and targets, the machine they ran on, and the two outputs (text, JSON).

use serde_json::{json, Map, Value};

/// A target and whether the figure meets it (`None`: not measurable in this run).
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    pub text: String,
    pub met: Option<bool>,
}

/// One measured number (`None` when it could not be measured; the notes say why).
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    pub key: String,
    pub label: String,
    pub value: Option<f64>,
    pub unit: &'static str,
    pub target: Option<Target>,
}

impl Figure {
    pub fn new(key: &str, label: &str, value: Option<f64>, unit: &'static str) -> Self {
        Figure {
            key: key.into(),
            label: label.into(),
            value,
            unit,
            target: None,
        }
    }

    /// Target `value ≤ limit`.
    pub fn at_most(mut self, limit: f64) -> Self {
        self.target = Some(Target {
            text: format!("<= {limit} {}", self.unit).trim_end().to_string(),
            met: self.value.map(|v| v <= limit),
        });
        self
    }

    /// Target `value ≥ limit`.
    pub fn at_least(mut self, limit: f64) -> Self {
        self.target = Some(Target {
            text: format!(">= {limit} {}", self.unit).trim_end().to_string(),
            met: self.value.map(|v| v >= limit),
        });
        self
    }
}

/// One benchmark's results.
#[derive(Clone, Debug, Default)]
pub struct Section {
    pub name: &'static str,
    pub title: String,
    pub figures: Vec<Figure>,
    pub notes: Vec<String>,
    /// Set when the benchmark could not run (or a required tool was missing).
    pub error: Option<String>,
    /// Raw details for the JSON report (settings, per-robot numbers...).
    pub details: Map<String, Value>,
}

impl Section {
    pub fn new(name: &'static str, title: String) -> Self {
        Section {
            name,
            title,
            ..Section::default()
        }
    }

    pub fn failed(name: &'static str, error: String) -> Self {
        Section {
            name,
            title: name.to_string(),
            error: Some(error),
            ..Section::default()
        }
    }

    pub fn figure(&mut self, figure: Figure) {
        self.figures.push(figure);
    }

    pub fn note(&mut self, note: impl Into<String>) {
        self.notes.push(note.into());
    }

    pub fn detail(&mut self, key: &str, value: Value) {
        self.details.insert(key.to_string(), value);
    }
}

fn command_line(program: &str, args: &[&str]) -> Option<String> {
    let out = std::process::Command::new(program)
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn cpu_model() -> Option<String> {
    let text = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    text.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_string())
}

fn meminfo_kib(field: &str) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with(field))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The load average now (the machine may be shared with other builds).
pub fn loadavg() -> Option<String> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
}

/// Jiffies of all CPUs from `/proc/stat`: (total, idle + iowait, steal).
pub fn cpu_times() -> Option<(u64, u64, u64)> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let line = stat.lines().next()?.strip_prefix("cpu ")?;
    let f: Vec<u64> = line
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    let total = f.iter().take(8).sum();
    Some((total, f.get(3)? + f.get(4)?, *f.get(7)?))
}

/// How busy the whole machine was between two [`cpu_times`] readings, and the hypervisor's
/// steal: notes for a section, since the machine may be shared.
pub fn machine_during(section: &mut Section, before: Option<(u64, u64, u64)>) {
    let (Some((t0, i0, s0)), Some((t1, i1, s1))) = (before, cpu_times()) else {
        return;
    };
    let total = t1.saturating_sub(t0).max(1) as f64;
    let busy = 100.0 * (total - i1.saturating_sub(i0) as f64) / total;
    let steal = 100.0 * s1.saturating_sub(s0) as f64 / total;
    section.detail(
        "machine_during",
        json!({"busy_pct_all_cores": busy, "steal_pct": steal, "loadavg_at_end": loadavg()}),
    );
    section.note(format!(
        "machine during this benchmark: {busy:.0}% busy over all cores (this benchmark included), {steal:.1}% stolen by the hypervisor, load {}",
        loadavg().unwrap_or_default()
    ));
}

/// `uname -a`, the CPU model, cores, memory and the load average.
pub fn machine() -> Value {
    json!({
        "uname": command_line("uname", &["-a"]),
        "cpu_model": cpu_model(),
        "cores": std::thread::available_parallelism().map(|n| n.get()).ok(),
        "memory_mib": meminfo_kib("MemTotal:").map(|k| k / 1024),
        "loadavg_at_start": loadavg(),
    })
}

/// UTC now as `YYYY-MM-DDTHH:MM:SSZ` (civil-from-days, no date crate needed).
pub fn utc_now() -> String {
    utc_of(std::time::SystemTime::now())
}

/// A time as `YYYY-MM-DDTHH:MM:SSZ`.
pub fn utc_of(time: std::time::SystemTime) -> String {
    let secs = time
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

fn figure_json(f: &Figure) -> Value {
    json!({
        "label": f.label,
        "value": f.value,
        "unit": f.unit,
        "target": f.target.as_ref().map(|t| t.text.clone()),
        "met": f.target.as_ref().and_then(|t| t.met),
    })
}

/// The whole JSON report.
pub fn to_json(machine: Value, started: &str, mode: &str, sections: &[Section]) -> Value {
    let mut benches = Map::new();
    for s in sections {
        let figures: Map<String, Value> = s
            .figures
            .iter()
            .map(|f| (f.key.clone(), figure_json(f)))
            .collect();
        benches.insert(
            s.name.to_string(),
            json!({
                "title": s.title,
                "error": s.error,
                "figures": figures,
                "notes": s.notes,
                "details": s.details,
            }),
        );
    }
    json!({
        "stoch_robot_version": env!("CARGO_PKG_VERSION"),
        "date_utc": started,
        "mode": mode,
        "machine": machine,
        "loadavg_at_end": loadavg(),
        "benchmarks": benches,
    })
}

fn format_value(value: Option<f64>, unit: &str) -> String {
    let Some(v) = value else {
        return "not measured".into();
    };
    let digits = if v == 0.0 || v.abs() >= 100.0 {
        0
    } else if v.abs() >= 10.0 {
        1
    } else if v.abs() >= 0.1 {
        2
    } else {
        4
    };
    format!("{v:.digits$} {unit}").trim_end().to_string()
}

/// The human-readable summary of one section.
pub fn to_text(s: &Section) -> String {
    let mut out = format!("== {} ==\n", s.title);
    if let Some(e) = &s.error {
        out.push_str(&format!("  could not run: {e}\n"));
    }
    let width = s.figures.iter().map(|f| f.label.len()).max().unwrap_or(0);
    for f in &s.figures {
        let target = match &f.target {
            Some(Target { text, met }) => {
                let verdict = match met {
                    Some(true) => "met",
                    Some(false) => "NOT met",
                    None => "unknown",
                };
                format!("   [target {text}: {verdict}]")
            }
            None => String::new(),
        };
        out.push_str(&format!(
            "  {:<width$}  {}{target}\n",
            f.label,
            format_value(f.value, f.unit)
        ));
    }
    for n in &s.notes {
        out.push_str(&format!("  note: {n}\n"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_and_missing_values() {
        let met = Figure::new("r", "ratio", Some(1.2), "").at_most(1.5);
        assert_eq!(met.target.as_ref().and_then(|t| t.met), Some(true));
        let missing = Figure::new("r", "ratio", None, "").at_most(1.5);
        assert_eq!(missing.target.as_ref().and_then(|t| t.met), None);
        let slow = Figure::new("x", "times cheaper", Some(80.0), "x").at_least(100.0);
        assert_eq!(slow.target.as_ref().and_then(|t| t.met), Some(false));
        assert!(utc_now().ends_with('Z') && utc_now().len() == 20);
    }
}
