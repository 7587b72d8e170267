//! Locating the built binaries: `std::env::current_exe()` is `target/<profile>/deps/<test>`,
//! and cargo puts the binaries in `target/<profile>/`. `cargo test -p stoch-tests` does not
//! build other packages' binaries, so a binary older than its sources is refused too.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

const BUILD_THEM: &str = "build them first with `cargo build --workspace --bins` \
                          (with --release too for a release test build)";

/// `target/<profile>/`, the directory of the workspace's binaries for this test build.
pub fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable has a path");
    let dir = exe.parent().unwrap_or(Path::new("."));
    match dir.file_name() {
        Some(name) if name == "deps" => dir.parent().unwrap_or(dir).to_path_buf(),
        _ => dir.to_path_buf(),
    }
}

/// The path of binary `name` in `dir`, or why it cannot be used.
pub fn find_in(dir: &Path, name: &str) -> Result<PathBuf, String> {
    let path = dir.join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!("{name} is not in {}: {BUILD_THEM}", dir.display()))
    }
}

/// The newest file under `dirs` (or among them) and its modification time.
fn newest_file(dirs: &[PathBuf]) -> Option<(PathBuf, SystemTime)> {
    let mut newest: Option<(PathBuf, SystemTime)> = None;
    let mut stack: Vec<PathBuf> = dirs.to_vec();
    while let Some(dir) = stack.pop() {
        // A file given directly (a library's lib.rs, say) counts by itself.
        if let Ok(modified) = std::fs::metadata(&dir).and_then(|m| m.modified()) {
            if dir.is_file() && newest.as_ref().is_none_or(|(_, t)| modified > *t) {
                newest = Some((dir.clone(), modified));
            }
        }
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let Ok(meta) = entry.metadata() else { continue };
            if meta.is_dir() {
                stack.push(path);
            } else if let Ok(modified) = meta.modified() {
                if newest.as_ref().is_none_or(|(_, t)| modified > *t) {
                    newest = Some((path, modified));
                }
            }
        }
    }
    newest
}

/// An error if a file under `sources` changed after `binary` was built.
pub fn check_fresh(binary: &Path, sources: &[PathBuf]) -> Result<(), String> {
    let built = std::fs::metadata(binary)
        .and_then(|m| m.modified())
        .map_err(|e| format!("{}: {e}", binary.display()))?;
    match newest_file(sources) {
        Some((source, modified)) if modified > built => Err(format!(
            "{} is older than {}: {BUILD_THEM}",
            binary.display(),
            source.display()
        )),
        _ => Ok(()),
    }
}

/// `src/` of each workspace package named. The first is the binary's own
/// package; of the others (its libraries) a binary's own sources (`src/main.rs`, `src/bin/`)
/// are left out, since changing them does not rebuild a binary that only links the library.
fn sources(packages: &[&str]) -> Vec<PathBuf> {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut roots = Vec::new();
    for (index, package) in packages.iter().enumerate() {
        let dir = workspace.join(package);
        let src = dir.join("src");
        if index == 0 {
            roots.push(src);
            continue;
        }
        let Ok(entries) = std::fs::read_dir(&src) else {
            continue;
        };
        roots.extend(
            entries
                .flatten()
                .map(|e| e.path())
                .filter(|p| !p.ends_with("main.rs") && !p.ends_with("bin")),
        );
    }
    roots
}

/// The path of binary `name` of this build, which depends on `packages`; panics with how to
/// build it when it is missing or older than their sources.
pub fn binary(name: &str, packages: &[&str]) -> PathBuf {
    let path = find_in(&bin_dir(), name).unwrap_or_else(|e| panic!("{e}"));
    check_fresh(&path, &sources(packages)).unwrap_or_else(|e| panic!("{e}"));
    path
}

pub fn robot() -> PathBuf {
    binary("stoch-robot", &["robot", "hardware", "protocol"])
}

pub fn operator() -> PathBuf {
    binary(
        "stoch-operator",
        &["operator", "robot", "hardware", "protocol"],
    )
}
