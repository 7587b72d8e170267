//! Writing the calibration into a configuration file, keeping its comments and layout.

use super::CalibrationResult;
use anyhow::Context;
use std::path::Path;

/// Sets `hardware.encoders.offset_rad` in the TOML file at `path`, leaving everything else as
/// it was (comments included).
pub fn update_config_file(path: &Path, result: &CalibrationResult) -> anyhow::Result<()> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut document: toml_edit::DocumentMut = text
        .parse()
        .with_context(|| format!("{} is not valid TOML", path.display()))?;
    let mut offsets = toml_edit::Array::new();
    for offset in result.offset_rad {
        offsets.push((offset * 1e6).round() / 1e6);
    }
    let hardware = document.entry("hardware").or_insert(toml_edit::table());
    let encoders = hardware
        .as_table_mut()
        .context("`hardware` in the file is not a table")?
        .entry("encoders")
        .or_insert(toml_edit::table());
    encoders
        .as_table_mut()
        .context("`hardware.encoders` in the file is not a table")?["offset_rad"] =
        toml_edit::value(offsets);
    std::fs::write(path, document.to_string())
        .with_context(|| format!("cannot write {}", path.display()))
}
