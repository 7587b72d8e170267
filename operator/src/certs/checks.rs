//! The checks of what `gen-certs` is asked to make: certificate names and robot hosts.
//!
//! Separate from `certs.rs` because they run before anything is made or written, so a bad
//! `--operator-cert`, `--viewer-cert` or `--robot-host` fails with a sentence and leaves the
//! directory untouched.

use std::net::IpAddr;

use anyhow::{anyhow, Result};

use super::{GenCertsArgs, OPERATOR_CN, VIEWER_CN};

/// Checks a certificate name: it becomes a file name, so the id rule applies, and it may not
/// be `ca` or `robot`.
fn check_name(flag: &str, name: &str) -> Result<()> {
    stoch_protocol::validate_operator_id(name).map_err(|e| {
        anyhow!(
            "{flag} {name:?} is not a valid certificate name: {}",
            e.to_string().replace("operator id", "name")
        )
    })?;
    if name == "ca" || name == "robot" {
        return Err(anyhow!(
            "{flag} {name:?} is not a valid certificate name: {name}.pem is the {} certificate",
            if name == "ca" { "CA's" } else { "robot's" }
        ));
    }
    Ok(())
}

/// Checks a `--robot-host`: an IP address or a DNS name.
pub(super) fn check_host(host: &str) -> Result<()> {
    if host.parse::<IpAddr>().is_ok() {
        return Ok(());
    }
    let labels_ok = !host.is_empty()
        && host.len() <= 253
        && host.split('.').all(|label| {
            !label.is_empty()
                && label.len() <= 63
                && !label.starts_with('-')
                && !label.ends_with('-')
                && label.chars().all(|c| c.is_ascii_alphanumeric() || c == '-')
        });
    if labels_ok {
        Ok(())
    } else {
        Err(anyhow!(
            "--robot-host {host:?} is neither an IP address nor a host name; host names are \
             letters, digits and '-' in labels separated by '.', e.g. stoch.local"
        ))
    }
}

/// The client certificates asked for: `(name, role)`.
pub(super) fn clients(args: &GenCertsArgs) -> Result<Vec<(String, &'static str)>> {
    let (operators, viewers) = if args.operators.is_empty() && args.viewers.is_empty() {
        (vec![OPERATOR_CN.to_string()], vec![VIEWER_CN.to_string()])
    } else {
        (args.operators.clone(), args.viewers.clone())
    };
    let mut out: Vec<(String, &'static str)> = Vec::new();
    for (flag, names, role) in [
        ("--operator-cert", operators, OPERATOR_CN),
        ("--viewer-cert", viewers, VIEWER_CN),
    ] {
        for name in names {
            check_name(flag, &name)?;
            if out.iter().any(|(n, _)| *n == name) {
                return Err(anyhow!(
                    "the certificate name {name:?} is given twice; every certificate needs its \
                     own name (it names the files)"
                ));
            }
            out.push((name, role));
        }
    }
    Ok(out)
}
