//! The JSON sidecar beside a table (`gains.csv` → `gains.json`): the
//! generator and version, the plant, the parameters, the grid, the tolerances, the
//! columns, the share of the grid, what the run did (the failed cells
//! with their reasons, the converged cells with a warning) and a
//! fingerprint of its CSV (rows, bytes, CRC-32); and the typed read of a
//! sidecar back.
//!
//! The fingerprint ties the sidecar to its CSV: the writers rename the
//! sidecar into place first and the CSV last, so a run killed between the
//! two leaves a new sidecar beside an old CSV, which
//! [`read_table_sidecar`] and [`check_pair`] refuse
//! ([`SidecarError::Mismatch`]). A sidecar
//! without a fingerprint (written before there were any) is taken as it
//! is.

use crate::params::Params;
use crate::solve::orbit::{OrbitWarning, SolverSettings};
use crate::solve::plant::PlantKind;
use crate::solve::s2s::JacobianMethod;
use crate::table::cell::CONTINUATION_STEP;
use crate::table::columns;
use crate::table::grid::{Grid, Shard};
use crate::ErrorClass;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A failed cell, as the sidecar records it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FailedCell {
    /// Desired apex height (m).
    pub h_d: f64,
    /// Desired apex velocity (m/s).
    pub v_d: f64,
    /// Why it failed.
    pub reason: String,
}

/// A cell with a warning, as the sidecar records it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Flagged {
    /// Desired apex height (m).
    pub h_d: f64,
    /// Desired apex velocity (m/s).
    pub v_d: f64,
    /// The warning.
    pub warning: OrbitWarning,
    /// As a sentence.
    pub message: String,
}

/// What a table run did.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TableSummary {
    /// Cells in the grid.
    pub cells: usize,
    /// Cells that failed.
    pub failed: Vec<FailedCell>,
    /// Converged cells with a warning.
    pub flagged: Vec<Flagged>,
}

/// The JSON sidecar: everything needed to know what the table is.
#[derive(Clone, Debug, Serialize)]
pub struct Sidecar<'a> {
    /// `slipsearch`.
    pub generator: &'static str,
    /// The crate version.
    pub version: &'static str,
    /// The plant whose map the cells were solved on (`"slip"` or
    /// `"rigid"`); a sidecar without it (written before plants) is the
    /// SLIP's.
    pub plant: PlantKind,
    /// How the S2S gains were computed (`"fd"` or `"exact"`); a sidecar
    /// without it (written before the exact Jacobian) is of FD gains.
    pub jacobian: JacobianMethod,
    /// The parameters, as the TOML file `--params` reads.
    pub params_toml: String,
    /// The parameters, as an object.
    pub params: serde_json::Value,
    /// The grid.
    pub grid: &'a Grid,
    /// Tolerances of the integration and the orbit solve.
    pub tolerances: serde_json::Value,
    /// The CSV columns.
    pub columns: Vec<&'static str>,
    /// The share of the grid this file holds (absent for the whole grid).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Failed cells and flagged ones.
    pub summary: &'a TableSummary,
    /// The fingerprint of the CSV beside it.
    pub csv: CsvFingerprint,
}

/// What a sidecar records of its CSV file, so that a sidecar beside
/// another CSV is told apart: the rows after the header, the bytes and
/// their CRC-32.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CsvFingerprint {
    /// Lines after the header.
    pub rows: usize,
    /// Length of the file.
    pub bytes: u64,
    /// CRC-32 (IEEE) of the whole file.
    pub crc32: u32,
}

impl CsvFingerprint {
    /// The fingerprint of the file at `path`, read in pieces.
    pub fn of_file(path: &Path) -> std::io::Result<CsvFingerprint> {
        use std::io::Read;
        let mut file = crate::io::input::open(path, crate::io::input::InputKind::GainTable)?;
        let mut fp = Fingerprinter::new();
        let mut buf = vec![0; 1 << 16];
        loop {
            match file.read(&mut buf) {
                Ok(0) => return Ok(fp.finish()),
                Ok(n) => fp.bytes(&buf[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
    }
}

/// `N rows, B bytes, CRC-32 0x…`.
impl std::fmt::Display for CsvFingerprint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} rows, {} bytes, CRC-32 {:#010x}",
            self.rows, self.bytes, self.crc32
        )
    }
}

/// A [`CsvFingerprint`] taken of a file as it is written.
#[derive(Clone, Debug, Default)]
pub struct Fingerprinter {
    crc: crc32fast::Hasher,
    bytes: u64,
    lines: usize,
}

impl Fingerprinter {
    /// Nothing written yet.
    pub fn new() -> Fingerprinter {
        Fingerprinter::default()
    }

    /// Bytes of the file, in order.
    pub fn bytes(&mut self, data: &[u8]) {
        self.crc.update(data);
        self.bytes += data.len() as u64;
        self.lines += data.iter().filter(|&&b| b == b'\n').count();
    }

    /// One line of the file and its line end.
    pub fn line(&mut self, text: &str) {
        self.bytes(text.as_bytes());
        self.bytes(b"\n");
    }

    /// The fingerprint of what was written.
    pub fn finish(&self) -> CsvFingerprint {
        CsvFingerprint {
            rows: self.lines.saturating_sub(1),
            bytes: self.bytes,
            crc32: self.crc.clone().finalize(),
        }
    }
}

impl<'a> Sidecar<'a> {
    /// The sidecar of the table of `plant` on `params` over the share
    /// `shard` of `grid`, whose run did `summary` and wrote the CSV of
    /// fingerprint `csv`.
    pub fn new(
        params: &Params,
        plant: PlantKind,
        jacobian: JacobianMethod,
        grid: &'a Grid,
        shard: Shard,
        summary: &'a TableSummary,
        csv: CsvFingerprint,
    ) -> Sidecar<'a> {
        let params_toml = params.to_toml();
        let params_value = toml::from_str::<toml::Table>(&params_toml)
            .ok()
            .and_then(|t| serde_json::to_value(t).ok())
            .unwrap_or(serde_json::Value::Null);
        let s = SolverSettings::default();
        Sidecar {
            generator: "slipsearch",
            version: env!("CARGO_PKG_VERSION"),
            plant,
            jacobian,
            params_toml,
            params: params_value,
            grid,
            tolerances: serde_json::json!({
                "method": params.method,
                "rtol": params.rtol,
                "atol": params.atol,
                "residual_tol": s.tol,
                "max_iter": s.max_iter,
                "fd_steps": s.fd,
                "continuation_step": CONTINUATION_STEP,
            }),
            columns: columns::names().collect(),
            shard: (shard != Shard::WHOLE).then_some(shard),
            summary,
            csv,
        }
    }
}

/// The sidecar's path beside `csv`: `gains.csv` → `gains.json`.
pub fn sidecar_path(csv: &Path) -> PathBuf {
    csv.with_extension("json")
}

/// The parameters and the plant a table was solved with, as its sidecar
/// records them (the rest of the sidecar is not read).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct SidecarParams {
    /// The parameters, as the TOML file `--params` reads.
    pub params_toml: String,
    /// The plant; a sidecar without it (written before plants) is the
    /// SLIP's.
    #[serde(default)]
    pub plant: PlantKind,
    /// How the gains were computed; a sidecar without it is of FD gains.
    #[serde(default)]
    pub jacobian: JacobianMethod,
}

impl SidecarParams {
    /// Whether the table was solved with the parameters `p` (compared by
    /// value, so a sidecar written by another version with other comments
    /// in its TOML still matches).
    ///
    /// A SLIP table depends on the SLIP's keys only: one solved with other
    /// rigid-plant keys (`foot_mass`, …) is still for `p`.
    pub fn is_for(&self, p: &Params) -> bool {
        match self.plant {
            PlantKind::Slip => p.matches_toml_slip(&self.params_toml),
            PlantKind::Rigid => p.matches_toml(&self.params_toml),
        }
    }
}

/// Why a sidecar could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SidecarError {
    /// The file cannot be read.
    #[error("cannot read the sidecar {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not JSON, or not of the shape asked for.
    #[error("{} is not a slipsearch sidecar: {source}", path.display())]
    Json {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    /// The table beside the sidecar cannot be read to check the pair.
    #[error("cannot read the table {}: {source}", path.display())]
    Table {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The sidecar records another CSV than the one beside it.
    #[error(
        "the sidecar {} does not belong to {}: it records a table of {recorded}, but {} has \
         {found}; a run was stopped between writing the two, or one of them was replaced. \
         Solve the table again, or remove the sidecar to use the table without it",
        sidecar.display(),
        csv.display(),
        csv.display()
    )]
    Mismatch {
        sidecar: PathBuf,
        csv: PathBuf,
        recorded: CsvFingerprint,
        found: CsvFingerprint,
    },
}

/// A sidecar that cannot be read or is not one is input: it belongs to a
/// table the caller named.
impl ErrorClass for SidecarError {
    fn is_input(&self) -> bool {
        true
    }
}

/// Reads the sidecar of the table `csv` ([`sidecar_path`]) as a `T`: the
/// whole of it as a [`serde_json::Value`], or the fields a [`SidecarParams`]
/// takes.
pub fn read_sidecar<T: DeserializeOwned>(csv: &Path) -> Result<T, SidecarError> {
    let path = sidecar_path(csv);
    let text = match crate::io::input::read_to_string(&path, crate::io::input::InputKind::Sidecar) {
        Ok(text) => text,
        Err(source) => return Err(SidecarError::Io { path, source }),
    };
    serde_json::from_str(&text).map_err(|source| SidecarError::Json { path, source })
}

/// What a run that drives a plant with its own parameters and the gains of
/// a table learns from the table's sidecar ([`check_for_run`]).
#[derive(Debug)]
pub struct RunCheck {
    /// The plant the sidecar names, when it could be read.
    pub plant: Option<PlantKind>,
    /// Why the gains may not be this run's, as sentences.
    pub warnings: Vec<String>,
}

/// Checks the sidecar of the table `csv` for a run of `plant` with
/// `params` (`sim`, `basin`, the Python package's `sim`). A table without a
/// sidecar is used as it is, without a word; one whose sidecar cannot be
/// read (too large, not a file, not one) with a warning; one whose sidecar
/// is another CSV's is refused. Other parameters or another plant than the
/// run's are warnings.
pub fn check_for_run(
    csv: &Path,
    params: &Params,
    plant: PlantKind,
) -> Result<RunCheck, SidecarError> {
    let mut warnings = Vec::new();
    let found = match read_table_sidecar::<SidecarParams>(csv) {
        Ok(found) => found,
        Err(e @ SidecarError::Mismatch { .. }) => return Err(e),
        Err(SidecarError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
            return Ok(RunCheck {
                plant: None,
                warnings,
            })
        }
        Err(e) => {
            warnings.push(format!(
                "{e}: its gains are used without checking their parameters or plant"
            ));
            return Ok(RunCheck {
                plant: None,
                warnings,
            });
        }
    };
    let sidecar = sidecar_path(csv);
    if !found.is_for(params) {
        warnings.push(format!(
            "{} was solved with other parameters than this run's (see {}); its gains are not \
             this model's",
            csv.display(),
            sidecar.display()
        ));
    }
    if found.plant != plant {
        warnings.push(format!(
            "{} holds gains of the {} plant (see {}), but this run drives the {plant} plant; for \
             the {plant} plant's own gains solve a table of that plant, or run without the table",
            csv.display(),
            found.plant,
            sidecar.display()
        ));
    }
    Ok(RunCheck {
        plant: Some(found.plant),
        warnings,
    })
}

/// Reads the sidecar of the table `csv` as [`read_sidecar`] does, after
/// checking that it belongs to the CSV beside it ([`check_pair`]).
pub fn read_table_sidecar<T: DeserializeOwned>(csv: &Path) -> Result<T, SidecarError> {
    let value: serde_json::Value = read_sidecar(csv)?;
    check_pair(csv, &value)?;
    serde_json::from_value(value).map_err(|source| SidecarError::Json {
        path: sidecar_path(csv),
        source,
    })
}

/// Checks that `sidecar`, read from the sidecar of the table `csv`,
/// belongs to it: the fingerprint it records (if any, a sidecar written
/// before fingerprints has none) is the CSV file's.
pub fn check_pair(csv: &Path, sidecar: &serde_json::Value) -> Result<(), SidecarError> {
    let Some(recorded) = sidecar.get("csv") else {
        return Ok(());
    };
    let path = sidecar_path(csv);
    let recorded: CsvFingerprint =
        serde_json::from_value(recorded.clone()).map_err(|source| SidecarError::Json {
            path: path.clone(),
            source,
        })?;
    let found = CsvFingerprint::of_file(csv).map_err(|source| SidecarError::Table {
        path: csv.to_owned(),
        source,
    })?;
    if found == recorded {
        Ok(())
    } else {
        Err(SidecarError::Mismatch {
            sidecar: path,
            csv: csv.to_owned(),
            recorded,
            found,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sidecar_reads_typed_or_says_why_not() {
        let dir = std::env::temp_dir().join(format!("slipsearch-sidecar-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let csv = dir.join("gains.csv");
        let json = dir.join("gains.json");
        assert_eq!(sidecar_path(&csv), json);
        let e = read_sidecar::<SidecarParams>(&csv).unwrap_err();
        assert!(matches!(e, SidecarError::Io { .. }), "{e}");
        std::fs::write(&json, "{\"params_toml\": 3}").unwrap();
        let e = read_sidecar::<SidecarParams>(&csv).unwrap_err();
        assert!(
            e.to_string()
                .starts_with(&format!("{} is not a slipsearch sidecar: ", json.display())),
            "{e}"
        );
        std::fs::write(&json, "{\"version\": \"0\", \"params_toml\": \"m = 1\\n\"}").unwrap();
        let found: SidecarParams = read_sidecar(&csv).unwrap();
        assert_eq!(found.params_toml, "m = 1\n");
        // Written before plants: the SLIP's; before the exact Jacobian: FD.
        assert_eq!(found.plant, PlantKind::Slip);
        assert_eq!(found.jacobian, JacobianMethod::Fd);
        std::fs::write(&json, "{\"jacobian\": \"exact\", \"params_toml\": \"\"}").unwrap();
        let found: SidecarParams = read_sidecar(&csv).unwrap();
        assert_eq!(found.jacobian, JacobianMethod::Exact);
        std::fs::write(&json, "{\"plant\": \"rigid\", \"params_toml\": \"\"}").unwrap();
        let found: SidecarParams = read_sidecar(&csv).unwrap();
        assert_eq!(found.plant, PlantKind::Rigid);
        std::fs::write(&json, "{\"plant\": \"pogo\", \"params_toml\": \"\"}").unwrap();
        let e = read_sidecar::<SidecarParams>(&csv).unwrap_err();
        assert!(e.to_string().contains("unknown variant `pogo`"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Parameters are compared by value: a sidecar whose TOML has another
    /// header comment (as written by an earlier version) is still this
    /// model's, while one changed value is not.
    #[test]
    fn sidecar_parameters_match_by_value() {
        let p = Params::pogox();
        let text = p.to_toml();
        let (header, body) = text.split_once('\n').unwrap();
        assert!(header.starts_with('#'));
        let older = SidecarParams {
            params_toml: format!("# slipsearch parameters (MODEL.md §2), SI units\n{body}"),
            plant: PlantKind::Slip,
            jacobian: JacobianMethod::Fd,
        };
        assert!(older.is_for(&p));
        let mut stiffer = p;
        stiffer.k += 1.0;
        assert!(!older.is_for(&stiffer));
        // The rigid keys do not change a SLIP table, but do a rigid one.
        let light = Params {
            foot_mass: 0.001,
            ..p
        };
        assert!(older.is_for(&light));
        let rigid = SidecarParams {
            plant: PlantKind::Rigid,
            ..older.clone()
        };
        assert!(rigid.is_for(&p) && !rigid.is_for(&light));
        let broken = SidecarParams {
            params_toml: "k = \"soft\"\n".into(),
            plant: PlantKind::Slip,
            jacobian: JacobianMethod::Fd,
        };
        assert!(!broken.is_for(&p));
    }
}
