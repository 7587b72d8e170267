//! Writing the certificates and keys: the directory (mode 0700) and each file with its mode
//! (0600 for keys), refusing to overwrite unless forced.
//!
//! Separate from `certs.rs` because this is the part that must keep the keys private on disk;
//! it knows nothing of certificates.

use std::io::Write as _;
use std::path::Path;

use anyhow::{anyhow, Result};

/// Creates `dir` (mode 0700: it holds the CA's key) unless it exists.
pub(super) fn create_dir(dir: &Path) -> Result<()> {
    if dir.is_dir() {
        return Ok(());
    }
    let mut builder = std::fs::DirBuilder::new();
    builder.recursive(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::DirBuilderExt;
        builder.mode(0o700);
    }
    builder
        .create(dir)
        .map_err(|e| anyhow!("could not create the directory {}: {e}", dir.display()))
}

pub(super) fn write_file(path: &Path, bytes: &[u8], mode: u32, force: bool) -> Result<()> {
    let mut options = std::fs::OpenOptions::new();
    options.write(true);
    if force {
        options.create(true).truncate(true);
    } else {
        options.create_new(true);
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.mode(mode);
    }
    let fail = |e: std::io::Error| anyhow!("could not write {}: {e}", path.display());
    let mut file = options.open(path).map_err(fail)?;
    // `mode` only applies to a new file: an overwritten key gets it too.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        file.set_permissions(std::fs::Permissions::from_mode(mode))
            .map_err(fail)?;
    }
    #[cfg(not(unix))]
    let _ = mode;
    file.write_all(bytes).map_err(fail)?;
    file.sync_all().map_err(fail)?;
    Ok(())
}
