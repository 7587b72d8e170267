//! The terminal summary of a `gen-certs` run: what each file is and the next steps, with the
//! commands to copy; and [`GeneratedCerts::path`], the lookup it is written with.
//!
//! Separate from `certs.rs` because it only formats a [`GeneratedCerts`] that is already made;
//! none of it touches rcgen or the file system.

use std::fmt::Write as _;
use std::path::Path;

use super::{FileKind, GeneratedCerts, OPERATOR_CN};

impl GeneratedCerts {
    /// The path of the file of `kind` (the first, for client files) named `name`, if written.
    pub fn path(&self, kind: FileKind, name: Option<&str>) -> Option<&Path> {
        self.files
            .iter()
            .find(|f| f.kind == kind && (name.is_none() || f.name.as_deref() == name))
            .map(|f| f.path.as_path())
    }

    /// What was written and what to do next, for the terminal.
    pub fn summary(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "wrote {} files in {}:",
            self.files.len(),
            self.dir.display()
        );
        let width = self
            .files
            .iter()
            .map(|f| f.path.display().to_string().len())
            .max()
            .unwrap_or(0);
        for f in &self.files {
            let what = match f.kind {
                FileKind::CaCertificate => {
                    "the CA certificate: for the robot and every operator and viewer".to_string()
                }
                FileKind::CaKey => {
                    "the CA's private key: keep it off the robot, offline if you can".to_string()
                }
                FileKind::RobotCertificate => format!(
                    "the robot's certificate, for {}",
                    self.robot_hosts.join(", ")
                ),
                FileKind::RobotKey => "the robot's private key".to_string(),
                FileKind::ClientCertificate { role } => {
                    let may = if role == OPERATOR_CN {
                        "may command"
                    } else {
                        "may only read"
                    };
                    format!("client certificate, CN {role} ({may})")
                }
                FileKind::ClientKey { .. } => "its private key".to_string(),
            };
            let _ = writeln!(out, "  {:width$}  {what}", f.path.display().to_string());
        }
        let _ = writeln!(
            out,
            "The certificates are valid for {} days, until {} (UTC).",
            self.days, self.valid_until
        );
        let host = self
            .robot_hosts
            .first()
            .map(String::as_str)
            .unwrap_or("<robot-host>");
        let ca = self.dir.join("ca.pem").display().to_string();
        let mut steps = Vec::new();
        if self.path(FileKind::RobotCertificate, None).is_some() {
            steps.push(format!(
                "Robot: copy {ca}, {} and {} to /etc/stoch/certs/ (the key mode 600, owned by \
                 the robot's user) and run it with deploy/zenoh/robot-mtls.json5.",
                self.show(FileKind::RobotCertificate, None),
                self.show(FileKind::RobotKey, None),
            ));
        }
        let command = |name: &str| {
            let cert = self.dir.join(format!("{name}.pem"));
            let key = self.dir.join(format!("{name}.key"));
            format!(
                "stoch-operator --connect tls/{host}:7447 --tls-ca {ca} --tls-cert {} --tls-key {}",
                cert.display(),
                key.display()
            )
        };
        for f in &self.files {
            if let (FileKind::ClientCertificate { role }, Some(name)) = (f.kind, &f.name) {
                let who = if role == OPERATOR_CN {
                    "Operator"
                } else {
                    "Viewer (read-only)"
                };
                steps.push(format!("{who} with {name}.pem: {}", command(name)));
            }
        }
        steps.push(format!(
            "Anonymous viewers (read-only) need no certificate: stoch-operator --connect \
             tcp/{host}:7448"
        ));
        let _ = writeln!(out, "\nNext steps:");
        for (i, step) in steps.iter().enumerate() {
            let _ = writeln!(out, "  {}. {step}", i + 1);
        }
        out
    }

    fn show(&self, kind: FileKind, name: Option<&str>) -> String {
        self.path(kind, name)
            .map(|p| p.display().to_string())
            .unwrap_or_default()
    }
}
