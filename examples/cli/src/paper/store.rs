// SPDX-License-Identifier: MIT OR Apache-2.0
//! The per-run CSV files of the study: appended row by row as runs finish (each row written
//! with one `write_all` and flushed), read back on `--resume`.
//!
//! A row is keyed by (model, theta_c, run). On opening an existing file for a resume:
//! - a last line without its newline is a row cut by an interruption: it is dropped (the file
//!   is truncated to the last complete line) and that run is done again;
//! - the header must be the model's header, and every complete line a record of that many
//!   fields with a key of the study and the study's seed, width and particles; anything else
//!   means the folder holds a different study, and the resume is refused with a message;
//! - a key may appear only once.
//!
//! When every run of an experiment is done, [`RunStore::normalize`] rewrites the file sorted by
//! (theta_c, run) (written to a temporary file, then renamed), so a finished study's CSV does
//! not depend on the order the runs finished in.

use crate::error::CliError;
use crate::model::{Model, Row, RunSpec};
use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The key of a row: model name, theta_c bits, run index.
pub type Key = (Model, u64, u32);

/// The key of a run.
pub fn key(spec: &RunSpec) -> Key {
    (spec.model, spec.theta_c.to_bits(), spec.run)
}

/// One row read back from a CSV file: its fields by column name.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// The column names (shared by every record of a file).
    pub header: std::sync::Arc<Vec<String>>,
    /// The fields.
    pub fields: Vec<String>,
}

impl Record {
    /// The text of column `name`.
    pub fn get(&self, name: &str) -> Option<&str> {
        let i = self.header.iter().position(|h| h == name)?;
        self.fields.get(i).map(String::as_str)
    }

    /// Column `name` as a number (NaN when the column is missing or not a number).
    pub fn num(&self, name: &str) -> f64 {
        self.get(name)
            .and_then(|s| s.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    }
}

/// An open per-run CSV file.
pub struct RunStore {
    path: PathBuf,
    file: File,
    model: Model,
}

fn io(path: &Path, what: &str, e: std::io::Error) -> CliError {
    CliError::runtime(format!("{what} {}: {e}", path.display()))
}

/// The CSV line of one record (with its newline).
pub fn line(fields: &[String]) -> Result<Vec<u8>, CliError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(fields)
        .map_err(|e| CliError::runtime(format!("formatting CSV: {e}")))?;
    w.into_inner()
        .map_err(|e| CliError::runtime(format!("formatting CSV: {e}")))
}

/// What opening a store found.
#[derive(Debug, Default)]
pub struct Opened {
    /// The complete rows already in the file, by key.
    pub done: HashMap<Key, Record>,
    /// Bytes of a cut last line that were dropped (0 if none).
    pub dropped_bytes: usize,
}

impl RunStore {
    /// Opens (or creates) the CSV of `model` at `path`. `planned` are the runs of the study
    /// (for the checks of a resume). Without `resume` an existing non-empty file is refused.
    pub fn open(
        path: &Path,
        model: Model,
        planned: &[RunSpec],
        resume: bool,
    ) -> Result<(RunStore, Opened), CliError> {
        let header: Vec<String> = model.header().iter().map(|s| s.to_string()).collect();
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(|e| io(path, "cannot open", e))?;
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes)
            .map_err(|e| io(path, "cannot read", e))?;
        let mut opened = Opened::default();
        if !bytes.is_empty() && !resume {
            return Err(CliError::usage(format!(
                "{} already holds runs; pass --resume to continue that study (or to redraw its \
                 figures), or choose another --out",
                path.display()
            )));
        }
        // Drop a cut last line.
        let keep = match bytes.iter().rposition(|&b| b == b'\n') {
            Some(p) => p + 1,
            None => 0,
        };
        if keep < bytes.len() {
            opened.dropped_bytes = bytes.len() - keep;
            bytes.truncate(keep);
            file.set_len(keep as u64)
                .map_err(|e| io(path, "cannot truncate", e))?;
        }
        file.seek(SeekFrom::End(0))
            .map_err(|e| io(path, "cannot seek", e))?;
        if bytes.is_empty() {
            file.write_all(&line(&header)?)
                .and_then(|_| file.flush())
                .map_err(|e| io(path, "cannot write", e))?;
        } else {
            opened.done = parse_rows(path, &bytes, &header, planned)?;
        }
        Ok((
            RunStore {
                path: path.to_path_buf(),
                file,
                model,
            },
            opened,
        ))
    }

    /// Appends one row and flushes it.
    pub fn append(&mut self, row: &Row) -> Result<(), CliError> {
        let l = line(&row.record())?;
        self.file
            .write_all(&l)
            .and_then(|_| self.file.flush())
            .map_err(|e| io(&self.path, "cannot write", e))
    }

    /// The model of this file.
    pub fn model(&self) -> Model {
        self.model
    }

    /// The path of this file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Rewrites the file with its rows sorted by (theta_c, run) (temporary file, then rename).
    pub fn normalize(&mut self) -> Result<(), CliError> {
        let rows = read_rows(&self.path)?;
        let header = rows
            .first()
            .map(|r| r.header.as_ref().clone())
            .unwrap_or_else(|| self.model.header().iter().map(|s| s.to_string()).collect());
        let mut sorted = rows;
        sorted.sort_by(|a, b| {
            a.num("theta_c")
                .total_cmp(&b.num("theta_c"))
                .then(a.num("run").total_cmp(&b.num("run")))
        });
        let tmp = self.path.with_extension("csv.tmp");
        let mut out = line(&header)?;
        for r in &sorted {
            out.extend(line(&r.fields)?);
        }
        std::fs::write(&tmp, &out).map_err(|e| io(&tmp, "cannot write", e))?;
        std::fs::rename(&tmp, &self.path).map_err(|e| io(&self.path, "cannot replace", e))?;
        self.file = OpenOptions::new()
            .append(true)
            .open(&self.path)
            .map_err(|e| io(&self.path, "cannot open", e))?;
        Ok(())
    }
}

fn parse_rows(
    path: &Path,
    bytes: &[u8],
    header: &[String],
    planned: &[RunSpec],
) -> Result<HashMap<Key, Record>, CliError> {
    let bad = |what: String| {
        CliError::usage(format!(
            "{}: {what}; it is not a file of this study (another size or seed?): choose another \
             --out or remove it",
            path.display()
        ))
    };
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(bytes);
    let got: Vec<String> = rdr
        .headers()
        .map_err(|e| bad(format!("unreadable header ({e})")))?
        .iter()
        .map(String::from)
        .collect();
    if got != header {
        return Err(bad("its header is not this build's header".into()));
    }
    let shared = std::sync::Arc::new(got);
    let plan: HashMap<Key, &RunSpec> = planned.iter().map(|s| (key(s), s)).collect();
    let mut done = HashMap::new();
    for (n, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| bad(format!("row {} unreadable ({e})", n + 1)))?;
        if rec.len() != header.len() {
            return Err(bad(format!(
                "row {} has {} fields, not {}",
                n + 1,
                rec.len(),
                header.len()
            )));
        }
        let r = Record {
            header: shared.clone(),
            fields: rec.iter().map(String::from).collect(),
        };
        let model = r.get("model").unwrap_or("");
        let theta = r.num("theta_c");
        let run: Option<u32> = r.get("run").and_then(|s| s.parse().ok());
        let spec = <Model as clap::ValueEnum>::value_variants()
            .iter()
            .find(|m| m.name() == model)
            .zip(run)
            .and_then(|(&m, k)| plan.get(&(m, theta.to_bits(), k)));
        let Some(spec) = spec else {
            return Err(bad(format!(
                "row {} ({model}, theta_c {theta}, run {:?}) is not a run of this study",
                n + 1,
                r.get("run")
            )));
        };
        let same = r.get("seed") == Some(spec.seed.to_string().as_str())
            && r.num("width") == spec.width
            && r.get("particles") == Some(spec.particles.to_string().as_str());
        if !same {
            return Err(bad(format!(
                "row {} has another seed, width or particle count than this study",
                n + 1
            )));
        }
        if done.insert(key(spec), r).is_some() {
            return Err(bad(format!("row {} repeats a run", n + 1)));
        }
    }
    Ok(done)
}

/// Every complete row of a per-run CSV file (a cut last line is ignored).
pub fn read_rows(path: &Path) -> Result<Vec<Record>, CliError> {
    let bytes = std::fs::read(path).map_err(|e| io(path, "cannot read", e))?;
    let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(&bytes[..keep]);
    let header: Vec<String> = rdr
        .headers()
        .map_err(|e| CliError::runtime(format!("{}: {e}", path.display())))?
        .iter()
        .map(String::from)
        .collect();
    let shared = std::sync::Arc::new(header);
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| CliError::runtime(format!("{}: {e}", path.display())))?;
        out.push(Record {
            header: shared.clone(),
            fields: rec.iter().map(String::from).collect(),
        });
    }
    Ok(out)
}
