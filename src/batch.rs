//! Batch fitting: many inputs × many models, in parallel, with a resumable
//! JSON-lines journal.
//!
//! [`fit_many`] is the library call (one result per (input, model), input
//! major); [`run`] is what `brdfkit batch` does: it hashes every input,
//! skips the (SHA-256, model, settings) already recorded in the journal,
//! fits the rest in parallel and appends one line per fit as soon as it
//! ends. A bad input is a recorded failure (a line with `error`), never a
//! stop.
//!
//! # The journal (`RESULTS.jsonl`)
//! One JSON object per line. A fit: the `fit --json` report object with four
//! keys added — `input` (the path as given or found), `bytes` (its size),
//! `sha256` (of its bytes, lower-case hex) and `settings` ([`settings_key`]).
//! A failure: `input`, `bytes`, `sha256` (`null` when the input could not be
//! read), `model`, `settings` and `error`, the message — a string, where a
//! fit's `error` is the object of its error measures. Only fits are
//! skipped on a rerun; a recorded failure is tried again (and recorded
//! again if it fails again), so a rerun still reports it.
//!
//! The journal is the one output brdfkit appends to instead of refusing
//! when it exists: appending is what makes a batch resumable, and every
//! line already in it is a finished fit that a rerun must keep.
//!
//! ```
//! use brdfkit::batch::{fit_many, Input};
//! use brdfkit::fit::{synth, FitConfig};
//! use brdfkit::models::ModelKind;
//! use brdfkit::Material;
//!
//! let truth = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=50").unwrap();
//! let s = synth::synthesize(&truth, &synth::SynthConfig { samples: 2000, ..Default::default() }).unwrap();
//! let inputs = [Input::samples("synthetic", s)];
//! let out = fit_many(&inputs, &[ModelKind::Lambert, ModelKind::Phong], &FitConfig::default());
//! assert_eq!(out.len(), 2);
//! assert_eq!(out[1].as_ref().unwrap().model, ModelKind::Phong);
//! ```

use crate::bases::FixedValue;
use crate::fit::{FitConfig, FitReport};
use crate::measured::{display_path, load_samples_from_bytes, read_input, LoadOptions};
use crate::models::ModelKind;
use crate::{Error, Result, SampleSet};
use sha2::{Digest, Sha256};
use std::borrow::Cow;
use std::collections::HashSet;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// One input of a batch: a file or a table already in memory.
#[derive(Debug, Clone)]
pub enum Input {
    /// A table file in any format brdfkit reads.
    Path(PathBuf),
    /// A sample table in memory; `name` stands for it in records and errors.
    Samples {
        /// How records name it.
        name: String,
        /// The table (shared, not copied).
        samples: Arc<SampleSet>,
    },
}

impl Input {
    /// An in-memory input called `name`.
    #[must_use]
    pub fn samples(name: impl Into<String>, samples: impl Into<Arc<SampleSet>>) -> Self {
        Input::Samples {
            name: name.into(),
            samples: samples.into(),
        }
    }

    /// How records and errors name the input.
    #[must_use]
    pub fn name(&self) -> String {
        match self {
            Input::Path(p) => display_path(p).display().to_string(),
            Input::Samples { name, .. } => name.clone(),
        }
    }
}

impl From<PathBuf> for Input {
    fn from(p: PathBuf) -> Self {
        Input::Path(p)
    }
}

impl From<&Path> for Input {
    fn from(p: &Path) -> Self {
        Input::Path(p.to_path_buf())
    }
}

/// The configuration a batch uses for `model`: `config` with the fixed
/// values restricted to the model's parameters (as [`crate::fit::compare`]
/// does, so `--fix f=50` applies to Phong and not to Lambert).
#[must_use]
pub fn model_config(model: ModelKind, config: &FitConfig) -> FitConfig {
    FitConfig {
        fixed: config.fixed.restricted(model.params()),
        ..config.clone()
    }
}

/// Checks the settings of a batch before any input is read: at least one
/// model, every fixed name a parameter of some model, and each model's
/// configuration valid ([`crate::fit::validate`]).
///
/// # Errors
/// The first problem, naming the parameter.
pub fn check_settings(models: &[ModelKind], config: &FitConfig) -> Result<()> {
    if models.is_empty() {
        return Err(Error::param("models", "no model given"));
    }
    for name in config.fixed.names() {
        if !models
            .iter()
            .any(|m| m.parameter_names().any(|n| n == name))
        {
            let names: Vec<&str> = models.iter().map(|m| m.name()).collect();
            return Err(Error::param(
                name,
                format!("not a parameter of any batch model ({})", names.join(", ")),
            ));
        }
    }
    for &m in models {
        crate::fit::validate(m, &model_config(m, config))?;
    }
    Ok(())
}

/// The settings that decide a fit's result besides the input and the
/// model, as one canonical string: metric, solver, lobe count, search
/// limits, the fixed values that apply to `model`, the θ cut-off (radians)
/// and the MERL cell position. Two fits with the same input hash, model and
/// key are the same fit.
///
/// ```
/// use brdfkit::batch::settings_key;
/// use brdfkit::fit::FitConfig;
/// use brdfkit::measured::LoadOptions;
/// use brdfkit::models::ModelKind;
/// let c = FitConfig::with_fixed(ModelKind::Phong, "f=50").unwrap();
/// let k = settings_key(ModelKind::Phong, &c, &LoadOptions::default());
/// assert!(k.contains("fix=f=50"));
/// // The fixed f is not Lambert's: its key does not change.
/// let l = settings_key(ModelKind::Lambert, &c, &LoadOptions::default());
/// assert_eq!(l, settings_key(ModelKind::Lambert, &FitConfig::default(), &LoadOptions::default()));
/// ```
#[must_use]
pub fn settings_key(model: ModelKind, config: &FitConfig, load: &LoadOptions) -> String {
    let c = model_config(model, config);
    let fix: Vec<String> = c
        .fixed
        .names()
        .map(|name| {
            let v = match c.fixed.get(name) {
                Some(FixedValue::Number(x)) => format!("{x:?}"),
                Some(FixedValue::Choice(w)) => (*w).to_string(),
                Some(FixedValue::Spectrum(s)) => {
                    serde_json::to_string(s).unwrap_or_else(|_| format!("{s:?}"))
                }
                None => String::new(),
            };
            format!("{name}={v}")
        })
        .collect();
    let search: Vec<String> = c
        .search
        .iter()
        .map(|(n, (lo, hi))| format!("{n}:{lo:?}:{hi:?}"))
        .collect();
    format!(
        "metric={};solver={};lobes={};scan={};iters={};polish={};search={};fix={};max_theta={};merl_cell={}",
        c.metric.name(),
        c.solver.name(),
        c.lobes,
        c.scan_points,
        c.max_iters,
        c.polish_iters,
        search.join(","),
        fix.join(","),
        load.max_theta.map_or_else(|| "none".to_string(), |t| format!("{t:?}")),
        load.merl_cell.name()
    )
}

/// The SHA-256 of `bytes` as lower-case hex.
#[must_use]
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// The SHA-256 of a table in memory: of its channel names, band wavelengths
/// and columns (θi, φi, θv, φv, each channel's values, the weights) as
/// little-endian f64 — equal tables, equal hashes.
#[must_use]
pub fn samples_sha256(s: &SampleSet) -> String {
    let mut h = Sha256::new();
    h.update(b"brdfkit-samples-v1\0");
    for name in s.channels().names() {
        h.update(name.as_bytes());
        h.update([0]);
    }
    for c in 0..s.channels().len() {
        h.update(s.channels().wavelength(c).to_le_bytes());
    }
    let mut col = |xs: &[f64]| {
        h.update((xs.len() as u64).to_le_bytes());
        for x in xs {
            h.update(x.to_le_bytes());
        }
    };
    col(s.theta_i());
    col(s.phi_i());
    col(s.theta_v());
    col(s.phi_v());
    for v in s.all_values() {
        col(v);
    }
    col(s.weight());
    hex(&h.finalize())
}

fn hex(d: &[u8]) -> String {
    use std::fmt::Write as _;
    let mut s = String::with_capacity(2 * d.len());
    for b in d {
        // Writing to a String cannot fail.
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// Where a journal line identifies its fit: (sha256, model, settings).
pub type Key = (String, String, String);

/// One (input, model) result as the journal records it.
#[derive(Debug)]
pub struct Record {
    /// How the input is named.
    pub input: String,
    /// The input's size in bytes (`None` for a table in memory or an
    /// unreadable file).
    pub bytes: Option<u64>,
    /// The input's SHA-256 (`None` when it could not be read).
    pub sha256: Option<String>,
    /// The model.
    pub model: ModelKind,
    /// [`settings_key`].
    pub settings: String,
    /// The fit, or why it failed.
    pub result: Result<FitReport>,
}

impl Record {
    /// The key a rerun skips on (only for a fit of a readable input).
    #[must_use]
    pub fn key(&self) -> Option<Key> {
        match (&self.sha256, &self.result) {
            (Some(h), Ok(_)) => Some((
                h.clone(),
                self.model.name().to_string(),
                self.settings.clone(),
            )),
            _ => None,
        }
    }

    /// The journal line (one JSON object, without the newline).
    ///
    /// # Errors
    /// [`Error::Data`] if the report cannot be serialised (a non-finite
    /// number).
    pub fn to_line(&self) -> Result<String> {
        use serde_json::{json, Value};
        let mut obj = match &self.result {
            Ok(r) => match serde_json::to_value(r) {
                Ok(Value::Object(m)) => m,
                Ok(_) => return Err(Error::Data("a report is not a JSON object".into())),
                Err(e) => return Err(Error::Data(format!("serialising a report: {e}"))),
            },
            Err(e) => {
                let mut m = serde_json::Map::new();
                m.insert("model".into(), json!(self.model.name()));
                m.insert("error".into(), json!(e.to_string()));
                m
            }
        };
        obj.insert("input".into(), json!(self.input));
        obj.insert("bytes".into(), json!(self.bytes));
        obj.insert("sha256".into(), json!(self.sha256));
        obj.insert("settings".into(), json!(self.settings));
        serde_json::to_string(&Value::Object(obj))
            .map_err(|e| Error::Data(format!("serialising a record: {e}")))
    }
}

/// The keys of the fits recorded in a journal, and how many of its lines
/// were not fits (failures, or a line cut short by an interruption).
#[derive(Debug, Default)]
pub struct Recorded {
    /// (sha256, model, settings) of each recorded fit.
    pub keys: HashSet<Key>,
    /// Lines that are not a recorded fit (failures and unreadable lines).
    pub other_lines: usize,
}

/// Reads the keys of the fits already in the journal `path`; a journal that
/// does not exist records nothing.
///
/// # Errors
/// [`Error::Io`] when it exists and cannot be read.
pub fn read_recorded(path: &Path) -> Result<Recorded> {
    let text = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Recorded::default()),
        Err(e) => return Err(Error::io(path, e)),
    };
    let mut out = Recorded::default();
    for line in text.split(|&b| b == b'\n') {
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        match parse_key(line) {
            Some(k) => {
                out.keys.insert(k);
            }
            None => out.other_lines += 1,
        }
    }
    Ok(out)
}

/// The key of a journal line that records a fit (a failure's `error` is
/// its message, a string; a fit's is the object of error measures).
#[must_use]
pub fn parse_key(line: &[u8]) -> Option<Key> {
    let v: serde_json::Value = serde_json::from_slice(line).ok()?;
    if !v.get("error").is_some_and(serde_json::Value::is_object) {
        return None;
    }
    let s = |k: &str| v.get(k)?.as_str().map(str::to_string);
    Some((s("sha256")?, s("model")?, s("settings")?))
}

/// A journal opened for appending: each [`Journal::append`] writes one
/// whole line and flushes it, so an interruption loses no finished fit.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<std::fs::File>,
}

impl Journal {
    /// Opens (or creates) `path` for appending. A journal whose last line
    /// was cut short (an interrupted write) gets a newline first, so the
    /// next record starts a line of its own.
    ///
    /// # Errors
    /// [`Error::Io`] naming the journal.
    pub fn open(path: &Path) -> Result<Self> {
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .read(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        if len > 0 {
            let mut last = [0u8; 1];
            file.seek(SeekFrom::Start(len - 1))
                .and_then(|_| file.read_exact(&mut last))
                .map_err(|e| Error::io(path, e))?;
            if last[0] != b'\n' {
                file.write_all(b"\n").map_err(|e| Error::io(path, e))?;
            }
        }
        Ok(Journal {
            path: path.to_path_buf(),
            file: Mutex::new(file),
        })
    }

    /// Appends `line` and a newline in one write, and flushes.
    ///
    /// # Errors
    /// [`Error::Io`] naming the journal.
    pub fn append(&self, line: &str) -> Result<()> {
        let mut buf = Vec::with_capacity(line.len() + 1);
        buf.extend_from_slice(line.as_bytes());
        buf.push(b'\n');
        // A poisoned lock means another append panicked mid-write; the file
        // itself is still usable.
        let mut f = self
            .file
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        f.write_all(&buf)
            .and_then(|()| f.flush())
            .map_err(|e| Error::io(&self.path, e))
    }
}

/// The inputs named by command-line arguments: a file as it is (a missing
/// one becomes a recorded failure); a directory searched recursively, in
/// name order, for files named as tables ([`TABLE_EXTENSIONS`]; symbolic
/// links to directories are not followed); `@LIST` a manifest, one path a line,
/// relative to the manifest's folder, blank lines and lines starting with
/// `#` skipped.
///
/// # Errors
/// [`Error::Io`] for a manifest or directory that cannot be read.
pub fn expand_inputs(args: &[String]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for a in args {
        if let Some(list) = a.strip_prefix('@') {
            let list = Path::new(list);
            let text = std::fs::read_to_string(list).map_err(|e| Error::io(list, e))?;
            let base = list.parent().unwrap_or(Path::new(""));
            for line in text.lines() {
                let line = line.trim();
                if line.is_empty() || line.starts_with('#') {
                    continue;
                }
                let p = Path::new(line);
                push_path(
                    &mut out,
                    &if p.is_absolute() {
                        p.to_path_buf()
                    } else {
                        base.join(p)
                    },
                )?;
            }
        } else {
            push_path(&mut out, Path::new(a))?;
        }
    }
    Ok(out)
}

fn push_path(out: &mut Vec<PathBuf>, p: &Path) -> Result<()> {
    if p.is_dir() {
        walk(p, out)
    } else {
        out.push(p.to_path_buf());
        Ok(())
    }
}

/// Extensions of the table files a directory search picks up.
pub const TABLE_EXTENSIONS: [&str; 6] = ["csv", "binary", "astm", "exr", "bsdf", "bin"];

/// True when `p` has one of [`TABLE_EXTENSIONS`] (any case). Content
/// sniffing alone would take any `KEY value` text file for ASTM.
fn is_table_name(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| TABLE_EXTENSIONS.iter().any(|t| e.eq_ignore_ascii_case(t)))
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for p in entries {
        let Ok(meta) = std::fs::symlink_metadata(&p) else {
            continue;
        };
        if meta.is_dir() {
            walk(&p, out)?;
        } else if std::fs::metadata(&p).is_ok_and(|m| m.is_file()) && is_table_name(&p) {
            out.push(p);
        }
    }
    Ok(())
}

/// Fits every input with every model (in parallel with the `parallel`
/// feature) and returns one result per (input, model) in input-major order:
/// `out[i * models.len() + j]` is input `i` with model `j`. A bad input or
/// a failed fit is an `Err` in its places; the others go on. Fixed values
/// apply to the models that have them ([`model_config`]).
#[must_use]
pub fn fit_many(
    inputs: &[Input],
    models: &[ModelKind],
    config: &FitConfig,
) -> Vec<Result<FitReport>> {
    fit_many_with(inputs, models, config, &LoadOptions::default())
}

/// [`fit_many`] reading files with `load` (θ cut-off, MERL cell position;
/// the cut-off applies to in-memory tables too).
#[must_use]
pub fn fit_many_with(
    inputs: &[Input],
    models: &[ModelKind],
    config: &FitConfig,
    load: &LoadOptions,
) -> Vec<Result<FitReport>> {
    let settings = check_settings(models, config);
    let per_input = |input: &Input| -> Vec<Result<FitReport>> {
        if let Err(e) = &settings {
            return models.iter().map(|_| Err(copy_error(e))).collect();
        }
        let todo: Vec<ModelKind> = models.to_vec();
        fit_input(input, &todo, config, load)
            .into_iter()
            .map(|r| r.result)
            .collect()
    };
    par_map(inputs, per_input).into_iter().flatten().collect()
}

/// Fits one input with each of `models`, loading it once; records carry
/// the input's size and hash.
#[must_use]
pub fn fit_input(
    input: &Input,
    models: &[ModelKind],
    config: &FitConfig,
    load: &LoadOptions,
) -> Vec<Record> {
    let name = input.name();
    let (bytes, sha256, samples) = match input {
        Input::Path(p) => match read_input(p) {
            Ok(b) => {
                let h = sha256_hex(&b);
                let s = load_samples_from_bytes(&b, p, load).map(Cow::Owned);
                (Some(b.len() as u64), Some(h), s)
            }
            Err(e) => (None, None, Err(e)),
        },
        Input::Samples { samples, .. } => {
            let s = match load.max_theta {
                Some(t) => Cow::Owned(samples.with_max_theta(t)),
                None => Cow::Borrowed(&**samples),
            };
            (None, Some(samples_sha256(samples)), Ok(s))
        }
    };
    fit_loaded(&name, bytes, sha256, samples, models, config, load, &|_| {})
}

/// Fits the loaded `samples` with each model; `sink` sees each record as
/// soon as its fit ends (the journal writes it there).
#[allow(clippy::too_many_arguments)]
fn fit_loaded(
    name: &str,
    bytes: Option<u64>,
    sha256: Option<String>,
    samples: Result<Cow<'_, SampleSet>>,
    models: &[ModelKind],
    config: &FitConfig,
    load: &LoadOptions,
    sink: &(dyn Fn(&Record) + Sync),
) -> Vec<Record> {
    let fit_one = |&m: &ModelKind| {
        let result = match &samples {
            Err(e) => Err(copy_error(e)),
            Ok(s) if s.is_empty() => Err(Error::Data(format!(
                "{name}: no samples{}",
                if load.max_theta.is_some() {
                    " left after the θ cut-off"
                } else {
                    ""
                }
            ))),
            Ok(s) => crate::fit::fit(s, m, &model_config(m, config)),
        };
        let r = Record {
            input: name.to_string(),
            bytes,
            sha256: sha256.clone(),
            model: m,
            settings: settings_key(m, config, load),
            result,
        };
        sink(&r);
        r
    };
    par_map(models, fit_one)
}

/// An equal error (the library's errors are not `Clone`: an I/O error is
/// rebuilt from its kind and message, which prints the same).
#[must_use]
pub fn copy_error(e: &Error) -> Error {
    match e {
        Error::Param { name, reason } => Error::param(name.clone(), reason.clone()),
        Error::UnknownModel(m) => Error::UnknownModel(m.clone()),
        Error::Parse {
            path,
            position,
            reason,
        } => Error::parse(path.clone(), position.clone(), reason.clone()),
        Error::Io { path, cause } => Error::io(
            path.clone(),
            std::io::Error::new(cause.kind(), cause.to_string()),
        ),
        Error::Exists(p) => Error::Exists(p.clone()),
        Error::Data(s) => Error::Data(s.clone()),
        Error::Fit(s) => Error::Fit(s.clone()),
    }
}

fn par_map<T: Sync, U: Send>(xs: &[T], f: impl Fn(&T) -> U + Sync + Send) -> Vec<U> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        xs.par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        xs.iter().map(f).collect()
    }
}

/// What a batch did.
#[derive(Debug, Default)]
pub struct Summary {
    /// Fits done and recorded by this run.
    pub fitted: usize,
    /// (input, model) pairs skipped because the journal had them.
    pub skipped: usize,
    /// Failures recorded by this run: (input, model, message).
    pub failed: Vec<(String, ModelKind, String)>,
}

/// Runs a batch: fits each of `inputs` with each of `models` that the
/// journal `output` does not already record (same SHA-256, model and
/// [`settings_key`]), appending one line per fit or failure as it ends.
/// `progress(done, total)` is called after each input (done counts inputs
/// whose every model is finished or skipped).
///
/// # Errors
/// Invalid settings ([`check_settings`]), or a journal that cannot be read
/// or written. Bad inputs are not errors: they are in
/// [`Summary::failed`] and in the journal.
pub fn run(
    inputs: &[PathBuf],
    models: &[ModelKind],
    config: &FitConfig,
    load: &LoadOptions,
    output: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Summary> {
    check_settings(models, config)?;
    let recorded = read_recorded(output)?;
    let journal = Journal::open(output)?;
    let journal_error: Mutex<Option<Error>> = Mutex::new(None);
    let done = AtomicUsize::new(0);
    let total = inputs.len();
    let per_input = |p: &PathBuf| -> Summary {
        let mut sum = Summary::default();
        let name = display_path(p).display().to_string();
        let (bytes, sha256, raw) = match read_input(p) {
            Ok(b) => (Some(b.len() as u64), Some(sha256_hex(&b)), Ok(b)),
            Err(e) => (None, None, Err(e)),
        };
        let todo: Vec<ModelKind> = models
            .iter()
            .copied()
            .filter(|m| {
                let skip = sha256.as_ref().is_some_and(|h| {
                    recorded.keys.contains(&(
                        h.clone(),
                        m.name().to_string(),
                        settings_key(*m, config, load),
                    ))
                });
                sum.skipped += usize::from(skip);
                !skip
            })
            .collect();
        if !todo.is_empty() {
            let samples = raw
                .and_then(|b| load_samples_from_bytes(&b, p, load))
                .map(Cow::Owned);
            let write = |r: &Record| {
                if let Err(e) = r.to_line().and_then(|l| journal.append(&l)) {
                    let mut slot = journal_error
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner);
                    slot.get_or_insert(e);
                }
            };
            let records = fit_loaded(&name, bytes, sha256, samples, &todo, config, load, &write);
            for r in records {
                match &r.result {
                    Ok(_) => sum.fitted += 1,
                    Err(e) => sum.failed.push((r.input.clone(), r.model, e.to_string())),
                }
            }
        }
        progress(done.fetch_add(1, Ordering::SeqCst) + 1, total);
        sum
    };
    let mut out = Summary::default();
    let sums = par_map(inputs, per_input);
    if let Some(e) = journal_error
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
    {
        return Err(e);
    }
    for s in sums {
        out.fitted += s.fitted;
        out.skipped += s.skipped;
        out.failed.extend(s.failed);
    }
    Ok(out)
}
