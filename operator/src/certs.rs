//! `stoch-operator gen-certs DIR`: the certificates of the mutual-TLS robot configuration
//! (`deploy/zenoh/robot-mtls.json5`), made with rcgen.
//!
//! It writes a new CA (`ca.pem`, `ca.key`), the robot's server certificate (`robot.pem`,
//! `robot.key`) with a subject alternative name for every `--robot-host`, and one client
//! certificate per operator and viewer (`NAME.pem`, `NAME.key`) whose common name is the role,
//! `operator` or `viewer`: the robot's access-control list reads the role from it. Keys are
//! written with mode 0600. Existing files are never overwritten without `force`.
//!
//! With `reuse_ca`, the CA already in the directory signs the new certificates (to add an
//! operator's laptop later): `ca.pem` and `ca.key` are read, not written, and the robot's
//! certificate is made only when robot hosts are given.
//!
//! This file has the arguments, the types and the making of the certificates (`gen_certs`);
//! the checks of the names and hosts asked for are in `certs/checks.rs`, the writing of the
//! files with their modes in `certs/files.rs`, and the terminal summary in `certs/summary.rs`.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Result};
use rcgen::{
    BasicConstraints, CertificateParams, DistinguishedName, DnType, ExtendedKeyUsagePurpose, IsCa,
    Issuer, KeyPair, KeyUsagePurpose,
};

mod checks;
mod files;
mod summary;

use checks::{check_host, clients};
use files::{create_dir, write_file};

/// The common name of the operator role's certificates (the robot's ACL matches it).
pub const OPERATOR_CN: &str = "operator";
/// The common name of the read-only role's certificates.
pub const VIEWER_CN: &str = "viewer";
/// Default validity of every certificate, days.
pub const DEFAULT_DAYS: u32 = 365;
/// Longest validity `--days` accepts (about 27 years).
pub const MAX_DAYS: u32 = 10_000;

/// The `gen-certs` subcommand's arguments.
#[derive(Clone, Debug, PartialEq, Eq, clap::Args)]
pub struct GenCertsArgs {
    /// Directory to write the files into (created if missing)
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// A name or IP address the robot is reached at, for its certificate (repeatable)
    /// [default: localhost and 127.0.0.1]
    #[arg(long = "robot-host", value_name = "NAME_OR_IP")]
    pub robot_hosts: Vec<String>,
    /// Make a client certificate with CN `operator` (may command) in NAME.pem and NAME.key
    /// (repeatable) [default: one named operator, when no --viewer-cert is given either]
    #[arg(long = "operator-cert", value_name = "NAME")]
    pub operators: Vec<String>,
    /// Make a client certificate with CN `viewer` (may only read) in NAME.pem and NAME.key
    /// (repeatable) [default: one named viewer, when no --operator-cert is given either]
    #[arg(long = "viewer-cert", value_name = "NAME")]
    pub viewers: Vec<String>,
    /// Days every certificate is valid for
    #[arg(long, value_name = "N", default_value_t = DEFAULT_DAYS)]
    pub days: u32,
    /// Sign with the CA already in DIR (ca.pem, ca.key) instead of making a new one; the
    /// robot's certificate is then made only if --robot-host is given
    #[arg(long)]
    pub reuse_ca: bool,
    /// Overwrite files that already exist
    #[arg(long)]
    pub force: bool,
}

impl GenCertsArgs {
    /// The defaults for `dir`: localhost, one operator and one viewer, [`DEFAULT_DAYS`].
    pub fn new(dir: impl Into<PathBuf>) -> GenCertsArgs {
        GenCertsArgs {
            dir: dir.into(),
            robot_hosts: Vec::new(),
            operators: Vec::new(),
            viewers: Vec::new(),
            days: DEFAULT_DAYS,
            reuse_ca: false,
            force: false,
        }
    }
}

/// What one file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    CaCertificate,
    CaKey,
    RobotCertificate,
    RobotKey,
    ClientCertificate { role: &'static str },
    ClientKey { role: &'static str },
}

impl FileKind {
    pub fn is_key(self) -> bool {
        matches!(
            self,
            FileKind::CaKey | FileKind::RobotKey | FileKind::ClientKey { .. }
        )
    }

    fn mode(self) -> u32 {
        if self.is_key() {
            0o600
        } else {
            0o644
        }
    }
}

/// One file written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WrittenFile {
    pub path: PathBuf,
    pub kind: FileKind,
    /// For client files: the certificate's name (the file stem).
    pub name: Option<String>,
}

/// What [`gen_certs`] made.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GeneratedCerts {
    pub dir: PathBuf,
    pub files: Vec<WrittenFile>,
    pub robot_hosts: Vec<String>,
    pub days: u32,
    /// `YYYY-MM-DD`, UTC.
    pub valid_until: String,
}

fn distinguished_name(common_name: &str, unit: Option<&str>) -> DistinguishedName {
    let mut dn = DistinguishedName::new();
    dn.push(DnType::OrganizationName, "Stoch");
    if let Some(unit) = unit {
        dn.push(DnType::OrganizationalUnitName, unit);
    }
    dn.push(DnType::CommonName, common_name);
    dn
}

fn rc(what: &str) -> impl FnOnce(rcgen::Error) -> anyhow::Error + '_ {
    move |e| anyhow!("could not make {what}: {e}")
}

/// Makes the CA, the robot's certificate and the client certificates in `args.dir`.
pub fn gen_certs(args: &GenCertsArgs) -> Result<GeneratedCerts> {
    if args.days == 0 || args.days > MAX_DAYS {
        return Err(anyhow!(
            "--days {} is out of range; allowed 1 to {MAX_DAYS}",
            args.days
        ));
    }
    let hosts = if args.robot_hosts.is_empty() && !args.reuse_ca {
        vec!["localhost".to_string(), "127.0.0.1".to_string()]
    } else {
        args.robot_hosts.clone()
    };
    for host in &hosts {
        check_host(host)?;
    }
    let clients = clients(args)?;

    let dir = &args.dir;
    let mut plan: Vec<(PathBuf, FileKind, Option<String>)> = Vec::new();
    if !args.reuse_ca {
        plan.push((dir.join("ca.pem"), FileKind::CaCertificate, None));
        plan.push((dir.join("ca.key"), FileKind::CaKey, None));
    }
    if !hosts.is_empty() {
        plan.push((dir.join("robot.pem"), FileKind::RobotCertificate, None));
        plan.push((dir.join("robot.key"), FileKind::RobotKey, None));
    }
    for (name, role) in &clients {
        plan.push((
            dir.join(format!("{name}.pem")),
            FileKind::ClientCertificate { role },
            Some(name.clone()),
        ));
        plan.push((
            dir.join(format!("{name}.key")),
            FileKind::ClientKey { role },
            Some(name.clone()),
        ));
    }
    if !args.force {
        let existing: Vec<String> = plan
            .iter()
            .filter(|(p, _, _)| p.symlink_metadata().is_ok())
            .map(|(p, _, _)| p.display().to_string())
            .collect();
        match existing.len() {
            0 => {}
            1 => {
                return Err(anyhow!(
                    "{} already exists; pass --force to overwrite it, or choose another directory",
                    existing[0]
                ))
            }
            _ => {
                return Err(anyhow!(
                    "{} already exist; pass --force to overwrite them, or choose another directory",
                    existing.join(", ")
                ))
            }
        }
    }

    // Backdated a day, so a robot whose clock is a little behind (no RTC on the Pi) still
    // accepts the certificates.
    let now = time::OffsetDateTime::now_utc();
    let not_before = now - time::Duration::days(1);
    let not_after = now + time::Duration::days(i64::from(args.days));
    let valid_until = format!(
        "{:04}-{:02}-{:02}",
        not_after.year(),
        u8::from(not_after.month()),
        not_after.day()
    );

    let mut contents: Vec<String> = Vec::new();
    let ca = if args.reuse_ca {
        existing_ca(dir)?
    } else {
        let ca_key = KeyPair::generate().map_err(rc("the CA's key"))?;
        let mut ca_params = CertificateParams::default();
        ca_params.distinguished_name = distinguished_name("Stoch robot CA", None);
        ca_params.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
        ca_params.key_usages = vec![
            KeyUsagePurpose::KeyCertSign,
            KeyUsagePurpose::CrlSign,
            KeyUsagePurpose::DigitalSignature,
        ];
        ca_params.not_before = not_before;
        ca_params.not_after = not_after;
        let cert = ca_params
            .self_signed(&ca_key)
            .map_err(rc("the CA certificate"))?;
        contents.push(cert.pem());
        contents.push(ca_key.serialize_pem());
        Issuer::new(ca_params, ca_key)
    };

    let leaf = |cn: &str,
                unit: Option<&str>,
                sans: Vec<String>,
                usage: ExtendedKeyUsagePurpose,
                what: &str|
     -> Result<(String, String)> {
        let key = KeyPair::generate().map_err(rc(what))?;
        let mut params = CertificateParams::new(sans).map_err(rc(what))?;
        params.distinguished_name = distinguished_name(cn, unit);
        params.is_ca = IsCa::ExplicitNoCa;
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        params.extended_key_usages = vec![usage];
        params.use_authority_key_identifier_extension = true;
        params.not_before = not_before;
        params.not_after = not_after;
        let cert = params.signed_by(&key, &ca).map_err(rc(what))?;
        Ok((cert.pem(), key.serialize_pem()))
    };

    if !hosts.is_empty() {
        let (robot_pem, robot_key) = leaf(
            "robot",
            None,
            hosts.clone(),
            ExtendedKeyUsagePurpose::ServerAuth,
            "the robot's certificate",
        )?;
        contents.push(robot_pem);
        contents.push(robot_key);
    }
    for (name, role) in &clients {
        let (pem, key) = leaf(
            role,
            Some(name),
            Vec::new(),
            ExtendedKeyUsagePurpose::ClientAuth,
            &format!("the certificate {name}"),
        )?;
        contents.push(pem);
        contents.push(key);
    }

    create_dir(dir)?;
    let mut files = Vec::new();
    for ((path, kind, name), text) in plan.into_iter().zip(contents) {
        write_file(&path, text.as_bytes(), kind.mode(), args.force)?;
        files.push(WrittenFile { path, kind, name });
    }
    Ok(GeneratedCerts {
        dir: dir.clone(),
        files,
        robot_hosts: hosts,
        days: args.days,
        valid_until,
    })
}

/// The CA of `dir/ca.pem` and `dir/ca.key`, for `--reuse-ca`.
fn existing_ca(dir: &Path) -> Result<Issuer<'static, KeyPair>> {
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read_to_string(&path)
            .map_err(|e| anyhow!("--reuse-ca: could not read {}: {e}", path.display()))
    };
    let (pem, key) = (read("ca.pem")?, read("ca.key")?);
    let key = KeyPair::from_pem(&key).map_err(|e| {
        anyhow!(
            "--reuse-ca: {} is not a private key rcgen can use: {e}",
            dir.join("ca.key").display()
        )
    })?;
    Issuer::from_ca_cert_pem(&pem, key).map_err(|e| {
        anyhow!(
            "--reuse-ca: {} is not a CA certificate rcgen can read: {e}",
            dir.join("ca.pem").display()
        )
    })
}

/// The subcommand: makes the files and prints what it wrote.
pub fn run(args: &GenCertsArgs) -> Result<u8> {
    let made = gen_certs(args)?;
    print!("{}", made.summary());
    Ok(0)
}
