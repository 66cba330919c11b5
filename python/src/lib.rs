//! `brdfkit._brdfkit`: the compiled half of the Python package. The Python
//! half (`brdfkit/__init__.py`) converts arguments (array-likes, dicts of
//! fixed values) and re-exports these names with docstrings and stubs.
//!
//! Every call converts brdfkit's typed errors into Python exceptions with
//! the same message ([`to_py`]); fits and batched evaluation run with the
//! GIL released (`py.allow_threads`).

use brdfkit::bases::Fixed;
use brdfkit::batch::{self, Input};
use brdfkit::fit::synth::{synthesize, Noise, Scheme, SynthConfig};
use brdfkit::fit::{FitConfig, FitReport, Metric, SolverKind};
use brdfkit::measured::{load_samples, merl::MerlCell, LoadOptions};
use brdfkit::models::ModelKind;
use brdfkit::spectrum::{Channels, MONO_WAVELENGTH_NM, RGB_WAVELENGTHS_NM};
use brdfkit::{Brdf, DirectionPairs, Error, Material, SampleSet};
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;

pyo3::create_exception!(
    _brdfkit,
    BrdfkitError,
    PyValueError,
    "Base of brdfkit's value errors (a ValueError)."
);
pyo3::create_exception!(
    _brdfkit,
    ParamError,
    BrdfkitError,
    "A parameter, option or setting that is unknown, malformed or out of range."
);
pyo3::create_exception!(
    _brdfkit,
    ParseError,
    BrdfkitError,
    "A file that cannot be parsed (the message names the file and position)."
);
pyo3::create_exception!(
    _brdfkit,
    DataError,
    BrdfkitError,
    "Data that cannot be used (arrays of different lengths, NaN, negative values, angles out of range)."
);
pyo3::create_exception!(_brdfkit, FitError, BrdfkitError, "A fit that failed.");
pyo3::create_exception!(
    _brdfkit,
    BrdfkitOSError,
    PyOSError,
    "An input or output file that cannot be read or written (an OSError)."
);

/// The Python exception for a brdfkit error, with its message.
fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::Param { .. } | Error::UnknownModel(_) => ParamError::new_err(msg),
        Error::Parse { .. } => ParseError::new_err(msg),
        Error::Data(_) => DataError::new_err(msg),
        Error::Fit(_) => FitError::new_err(msg),
        Error::Io { .. } | Error::Exists(_) => BrdfkitOSError::new_err(msg),
    }
}

/// The exception class name for a brdfkit error (to rebuild it elsewhere).
fn kind_name(e: &Error) -> &'static str {
    match e {
        Error::Param { .. } | Error::UnknownModel(_) => "ParamError",
        Error::Parse { .. } => "ParseError",
        Error::Data(_) => "DataError",
        Error::Fit(_) => "FitError",
        Error::Io { .. } | Error::Exists(_) => "BrdfkitOSError",
    }
}

/// `obj` as a C-contiguous float64 array (`numpy.ascontiguousarray`).
fn array<'py>(
    py: Python<'py>,
    name: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let np = py.import("numpy")?;
    let a = np
        .call_method1("ascontiguousarray", (obj, np.getattr("float64")?))
        .map_err(|e| DataError::new_err(format!("{name}: not an array of numbers ({e})")))?;
    a.downcast_into::<PyArrayDyn<f64>>()
        .map_err(|_| DataError::new_err(format!("{name}: not a float64 array")))
}

/// `obj` as a 1-D float64 column.
fn vector(py: Python<'_>, name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let a = array(py, name, obj)?;
    if a.ndim() != 1 {
        return Err(DataError::new_err(format!(
            "{name} has shape {:?} where a 1-D array is needed",
            a.shape()
        )));
    }
    let ro = a.readonly();
    Ok(ro
        .as_slice()
        .map_err(|_| DataError::new_err(format!("{name}: the array is not contiguous")))?
        .to_vec())
}

/// A number (0-d) or a 1-D column: (the number, None) or (NaN, Some(column)).
fn scalar_or_vector(
    py: Python<'_>,
    name: &str,
    obj: &Bound<'_, PyAny>,
) -> PyResult<(f64, Option<Vec<f64>>)> {
    let np = py.import("numpy")?;
    let ndim: usize = np
        .call_method1("ndim", (obj,))
        .and_then(|d| d.extract())
        .map_err(|e| DataError::new_err(format!("{name}: not an array of numbers ({e})")))?;
    if ndim == 0 {
        let x: f64 = obj
            .extract()
            .map_err(|_| DataError::new_err(format!("{name}: not a number")))?;
        return Ok((x, None));
    }
    Ok((f64::NAN, Some(vector(py, name, obj)?)))
}

/// The library's "sample k: theta_i = …" as "theta_i[k] = …" (the
/// array and index a Python caller passed).
fn rename_sample(m: &str) -> String {
    let Some(rest) = m.strip_prefix("sample ") else {
        return m.to_string();
    };
    let Some((k, tail)) = rest.split_once(": ") else {
        return m.to_string();
    };
    if let Some((chan, tail)) = k.split_once(", channel ") {
        return format!("values[{chan}] (channel {tail}): {}", tail_after(m));
    }
    match tail.split_once(' ') {
        Some((name, more)) if name.chars().all(|c| c.is_ascii_lowercase() || c == '_') => {
            if name == "weight" {
                format!("weight[{k}] = {}", more)
            } else {
                format!("{name}[{k}] {more}")
            }
        }
        _ => format!("sample {k}: {tail}"),
    }
}

fn tail_after(m: &str) -> &str {
    m.split_once(": ").map_or(m, |(_, t)| t)
}

/// A `k=v,…` text from a dict (values: numbers, RGB triples, words).
fn dict_text(d: &Bound<'_, PyDict>) -> PyResult<String> {
    let mut parts = Vec::new();
    for (k, v) in d.iter() {
        let k: String = k.extract()?;
        parts.push(format!("{k}={}", value_text(&k, &v)?));
    }
    Ok(parts.join(","))
}

/// One parameter value as the command line writes it.
fn value_text(name: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = v.extract::<String>() {
        return Ok(s);
    }
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(ParamError::new_err(format!(
            "parameter `{name}`: a bool is not a value"
        )));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(format!("{x:?}"));
    }
    if let Ok(xs) = v.extract::<Vec<f64>>() {
        if xs.len() == 3 {
            return Ok(xs
                .iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(":"));
        }
        return Err(ParamError::new_err(format!(
            "parameter `{name}`: {} values where a number or an RGB triple is needed",
            xs.len()
        )));
    }
    Err(ParamError::new_err(format!(
        "parameter `{name}`: not a number, an RGB triple or a word"
    )))
}

/// `fix` as text: None, a `k=v,…` string or a dict.
fn fix_text(fix: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
    match fix {
        None => Ok(String::new()),
        Some(f) if f.is_none() => Ok(String::new()),
        Some(f) => {
            if let Ok(d) = f.downcast::<PyDict>() {
                dict_text(d)
            } else {
                f.extract::<String>()
                    .map_err(|_| ParamError::new_err("parameter `fix`: a `k=v,…` string or a dict"))
            }
        }
    }
}

/// A measured or synthetic sample table (shared, never copied on the Rust side).
#[pyclass(name = "SampleSet", module = "brdfkit", frozen)]
#[derive(Clone)]
pub struct PySampleSet {
    inner: Arc<SampleSet>,
}

#[pymethods]
impl PySampleSet {
    /// A table from numpy arrays (or anything `numpy.asarray` takes):
    /// `theta_i, phi_i, theta_v, phi_v` (N,) in radians; `values` (N,) for a
    /// mono table, (N, 3) for RGB, or (N, L) with `lambda_nm` (L,) for a
    /// spectral table; `weight` (N,) ≥ 0, default 1. Validated as the CSV
    /// reader validates: a `DataError` (a ValueError) names the array and
    /// the index of a length mismatch, NaN, negative value or angle out of
    /// range (θ ∈ [0, π/2]). The arrays are copied once into the table.
    #[staticmethod]
    #[pyo3(signature = (theta_i, phi_i, theta_v, phi_v, values, weight=None, lambda_nm=None))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays(
        py: Python<'_>,
        theta_i: &Bound<'_, PyAny>,
        phi_i: &Bound<'_, PyAny>,
        theta_v: &Bound<'_, PyAny>,
        phi_v: &Bound<'_, PyAny>,
        values: &Bound<'_, PyAny>,
        weight: Option<&Bound<'_, PyAny>>,
        lambda_nm: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let angles = [
            ("theta_i", theta_i),
            ("phi_i", phi_i),
            ("theta_v", theta_v),
            ("phi_v", phi_v),
        ]
        .into_iter()
        .map(|(name, o)| vector(py, name, o))
        .collect::<PyResult<Vec<_>>>()?;
        let n = angles[0].len();
        let names = ["theta_i", "phi_i", "theta_v", "phi_v"];
        for (name, a) in names.iter().zip(&angles).skip(1) {
            if a.len() != n {
                return Err(DataError::new_err(format!(
                    "{name} has {} elements where theta_i has {n}",
                    a.len()
                )));
            }
        }
        let v = array(py, "values", values)?;
        let shape = v.shape().to_vec();
        let ncols = match shape.as_slice() {
            [m] if *m == n => 1,
            [m, c] if *m == n && *c >= 1 => *c,
            _ => {
                return Err(DataError::new_err(format!(
                    "values has shape {shape:?} where (N,), (N, 3) or (N, L) with N = {n} (the length of theta_i) is needed"
                )))
            }
        };
        let lam = lambda_nm.map(|l| vector(py, "lambda_nm", l)).transpose()?;
        let channels = match lam {
            Some(l) => {
                if l.len() != ncols || shape.len() != 2 {
                    return Err(DataError::new_err(format!(
                        "lambda_nm has {} wavelengths where values has {} columns (spectral values are (N, L))",
                        l.len(),
                        if shape.len() == 2 { ncols } else { 0 }
                    )));
                }
                Channels::Spectral(l)
            }
            None if shape.len() == 1 => Channels::Mono,
            None if ncols == 3 => Channels::Rgb,
            None => {
                return Err(DataError::new_err(format!(
                    "values has {ncols} columns: 3 for RGB, or pass lambda_nm for a spectral table"
                )))
            }
        };
        let ro = v.readonly();
        let flat = ro
            .as_slice()
            .map_err(|_| DataError::new_err("values: the array is not contiguous"))?;
        // values is (N, ncols) in row-major order: column c is flat[k*ncols + c].
        let cols: Vec<Vec<f64>> = (0..ncols)
            .map(|c| (0..n).map(|k| flat[k * ncols + c]).collect())
            .collect();
        let weight = weight.map(|w| vector(py, "weight", w)).transpose()?;
        if let Some(w) = &weight {
            if w.len() != n {
                return Err(DataError::new_err(format!(
                    "weight has {} elements where theta_i has {n}",
                    w.len()
                )));
            }
        }
        let mut it = angles.into_iter();
        let (Some(ti), Some(pi), Some(tv), Some(pv)) = (it.next(), it.next(), it.next(), it.next())
        else {
            return Err(DataError::new_err("internal: four angle arrays expected"));
        };
        let s = SampleSet::new(ti, pi, tv, pv, channels, cols, weight).map_err(|e| match e {
            Error::Data(m) => DataError::new_err(rename_sample(&m)),
            e => to_py(e),
        })?;
        Ok(PySampleSet { inner: Arc::new(s) })
    }

    /// Number of direction pairs.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// `"mono"`, `"rgb"` or `"spectral"`.
    #[getter]
    fn layout(&self) -> &'static str {
        match self.inner.channels() {
            Channels::Mono => "mono",
            Channels::Rgb => "rgb",
            Channels::Spectral(_) => "spectral",
        }
    }

    /// The columns as new numpy arrays: a dict with `theta_i`, `phi_i`,
    /// `theta_v`, `phi_v`, `weight` and `value` (N,) or `rgb` (N, 3) or
    /// `value` (N, L) with `lambda_nm` (L,).
    fn to_arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner;
        let d = PyDict::new(py);
        d.set_item("theta_i", PyArray1::from_slice(py, s.theta_i()))?;
        d.set_item("phi_i", PyArray1::from_slice(py, s.phi_i()))?;
        d.set_item("theta_v", PyArray1::from_slice(py, s.theta_v()))?;
        d.set_item("phi_v", PyArray1::from_slice(py, s.phi_v()))?;
        let vals = s.all_values();
        match s.channels() {
            Channels::Mono => d.set_item("value", PyArray1::from_slice(py, s.values(0)))?,
            ch => {
                let n = s.len();
                let m = vals.len();
                let mut flat = Vec::with_capacity(n * m);
                for k in 0..n {
                    for col in vals {
                        flat.push(col[k]);
                    }
                }
                let a = PyArray1::from_vec(py, flat).reshape([n, m])?;
                if let Channels::Spectral(l) = ch {
                    d.set_item("value", a)?;
                    d.set_item("lambda_nm", PyArray1::from_slice(py, l))?;
                } else {
                    d.set_item("rgb", a)?;
                }
            }
        }
        d.set_item("weight", PyArray1::from_slice(py, s.weight()))?;
        Ok(d)
    }

    /// The SHA-256 of the table's columns (the key `fit_many` journals use).
    fn sha256(&self) -> String {
        batch::samples_sha256(&self.inner)
    }

    fn __repr__(&self) -> String {
        format!("SampleSet({} pairs, {})", self.inner.len(), self.layout())
    }
}

/// A reflection model with its parameters.
#[pyclass(name = "Material", module = "brdfkit", frozen)]
#[derive(Clone)]
pub struct PyMaterial {
    inner: Material,
}

#[pymethods]
impl PyMaterial {
    /// `Material(model, **params)`: a model by name (`lambert`, `phong`,
    /// `cook-torrance`) with its parameters and options as keywords, as
    /// `brdfkit eval --model M --params k=v,…` takes them: a number, an RGB
    /// triple (a sequence of 3 numbers) or an option word
    /// (`Material("phong", rho_d=0.3, rho_s=0.5, f=50, lobe="halfway")`).
    /// Every name, value and range is checked (`ParamError`).
    #[new]
    #[pyo3(signature = (model, **params))]
    fn new(model: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let text = match params {
            Some(d) => dict_text(d)?,
            None => String::new(),
        };
        Material::from_args(model, &text)
            .map(|inner| PyMaterial { inner })
            .map_err(to_py)
    }

    /// A material from JSON: `{"model": …, "params": {…}}` or a `fit --json`
    /// report (its `material`).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let v: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| ParseError::new_err(format!("material JSON: {e}")))?;
        let m = match v.get("material") {
            Some(m) => m.clone(),
            None => v,
        };
        serde_json::from_value(m)
            .map(|inner| PyMaterial { inner })
            .map_err(|e| ParseError::new_err(format!("material JSON: {e}")))
    }

    /// The material as JSON (`{"model", "params"}`).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| DataError::new_err(e.to_string()))
    }

    /// The material as a dict (`{"model", "params"}`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.to_json()?,))
    }

    /// The model's name.
    #[getter]
    fn model(&self) -> &'static str {
        self.inner.kind().name()
    }

    /// True when a coefficient is RGB (`eval` returns (N, 3)).
    #[getter]
    fn is_rgb(&self) -> bool {
        self.inner.is_rgb()
    }

    /// R (1/sr) at each direction pair: arrays (N,) of angles in radians
    /// (θ ∈ [0, π]; a direction on or below the horizon gives 0), or
    /// scalars broadcast to N. Returns (N,) for a mono or spectral material
    /// at `lambda_nm` (a number or (N,); default 550 nm), and (N, 3) for an
    /// RGB material when `lambda_nm` is not given, at the channels'
    /// wavelengths (610, 550, 465) nm, as `brdfkit eval` prints r, g, b.
    /// Vectorised (the batched path), with the GIL released.
    #[pyo3(signature = (theta_i, phi_i, theta_v, phi_v, lambda_nm=None))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        theta_i: &Bound<'py, PyAny>,
        phi_i: &Bound<'py, PyAny>,
        theta_v: &Bound<'py, PyAny>,
        phi_v: &Bound<'py, PyAny>,
        lambda_nm: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyObject> {
        let raw = [
            ("theta_i", theta_i),
            ("phi_i", phi_i),
            ("theta_v", theta_v),
            ("phi_v", phi_v),
        ]
        .into_iter()
        .map(|(name, o)| scalar_or_vector(py, name, o))
        .collect::<PyResult<Vec<_>>>()?;
        let lam = lambda_nm
            .map(|l| scalar_or_vector(py, "lambda_nm", l))
            .transpose()?;
        let names = ["theta_i", "phi_i", "theta_v", "phi_v"];
        // The first array given sets N; the others must have its length.
        let reference = names
            .iter()
            .zip(&raw)
            .find_map(|(name, (_, v))| v.as_ref().map(|v| (*name, v.len())));
        let n = reference.map_or(1, |r| r.1);
        if let Some((rname, rlen)) = reference {
            for (name, (_, v)) in names.iter().zip(&raw) {
                if let Some(v) = v {
                    if v.len() != rlen {
                        return Err(DataError::new_err(format!(
                            "{name} has {} elements where {rname} has {rlen}",
                            v.len()
                        )));
                    }
                }
            }
        }
        let full = |(x, v): &(f64, Option<Vec<f64>>)| v.clone().unwrap_or_else(|| vec![*x; n]);
        let c: Vec<Vec<f64>> = raw.iter().map(full).collect();
        let lam: Option<Vec<f64>> = lam.map(|(x, v)| v.unwrap_or_else(|| vec![x]));
        let cols = [
            ("theta_i", c[0].as_slice()),
            ("phi_i", c[1].as_slice()),
            ("theta_v", c[2].as_slice()),
            ("phi_v", c[3].as_slice()),
        ];
        let lam = lam.as_deref();
        check_eval_inputs(&cols, lam, n)?;
        let [ti, pi, tv, pv] = cols.map(|c| c.1);
        let m = &self.inner;
        if m.is_rgb() && lam.is_none() {
            let out = py.allow_threads(|| {
                let pairs = DirectionPairs::from_angles(ti, pi, tv, pv);
                let chans: Vec<Vec<f64>> = RGB_WAVELENGTHS_NM
                    .iter()
                    .map(|&l| eval_column(m, l, ti, pi, tv, pv, &pairs))
                    .collect();
                let mut flat = Vec::with_capacity(3 * n);
                for k in 0..n {
                    for c in &chans {
                        flat.push(c[k]);
                    }
                }
                flat
            });
            let a: Bound<'py, PyArray2<f64>> = PyArray1::from_vec(py, out).reshape([n, 3])?;
            return Ok(a.into_any().unbind());
        }
        let out = py.allow_threads(|| match lam {
            None => {
                let pairs = DirectionPairs::from_angles(ti, pi, tv, pv);
                eval_column(m, MONO_WAVELENGTH_NM, ti, pi, tv, pv, &pairs)
            }
            Some(l) if l.len() == 1 => {
                let pairs = DirectionPairs::from_angles(ti, pi, tv, pv);
                eval_column(m, l[0], ti, pi, tv, pv, &pairs)
            }
            Some(l) => (0..n)
                .map(|k| m.eval(l[k], pi[k], ti[k], pv[k], tv[k]))
                .collect(),
        });
        Ok(PyArray1::from_vec(py, out).into_any().unbind())
    }

    fn __repr__(&self) -> PyResult<String> {
        Ok(format!("Material({})", self.to_json()?))
    }
}

/// One wavelength over all pairs: the batched path for directions in the
/// upper hemisphere, the scalar one (which gives 0 below the horizon) for
/// any pair that has a direction on or below it.
fn eval_column(
    m: &Material,
    lambda: f64,
    ti: &[f64],
    pi: &[f64],
    tv: &[f64],
    pv: &[f64],
    pairs: &DirectionPairs,
) -> Vec<f64> {
    let mut out = vec![0.0; ti.len()];
    m.eval_batch(lambda, pairs.as_ref(), &mut out);
    for k in 0..ti.len() {
        if ti[k] >= std::f64::consts::FRAC_PI_2 || tv[k] >= std::f64::consts::FRAC_PI_2 {
            out[k] = m.eval(lambda, pi[k], ti[k], pv[k], tv[k]);
        }
    }
    out
}

/// Lengths equal; θ ∈ [0, π], φ finite, λ finite and > 0 — a `DataError`
/// naming the array and the index otherwise.
fn check_eval_inputs(cols: &[(&str, &[f64]); 4], lam: Option<&[f64]>, n: usize) -> PyResult<()> {
    for (name, c) in cols.iter().skip(1) {
        if c.len() != n {
            return Err(DataError::new_err(format!(
                "{name} has {} elements where theta_i has {n}",
                c.len()
            )));
        }
    }
    for (name, c) in cols {
        let theta = name.starts_with("theta");
        if let Some(k) = c.iter().position(|&x| {
            if theta {
                !(0.0..=std::f64::consts::PI).contains(&x)
            } else {
                !x.is_finite()
            }
        }) {
            return Err(DataError::new_err(if theta {
                format!("{name}[{k}] = {} is outside [0, π]", c[k])
            } else {
                format!("{name}[{k}] = {} is not finite", c[k])
            }));
        }
    }
    if let Some(l) = lam {
        if l.len() != 1 && l.len() != n {
            return Err(DataError::new_err(format!(
                "lambda_nm has {} elements where theta_i has {n}",
                l.len()
            )));
        }
        if let Some(k) = l.iter().position(|&x| !(x.is_finite() && x > 0.0)) {
            return Err(DataError::new_err(format!(
                "lambda_nm[{k}] = {} is not a finite wavelength > 0 nm",
                l[k]
            )));
        }
    }
    Ok(())
}

/// The result of a fit.
#[pyclass(name = "FitReport", module = "brdfkit", frozen)]
#[derive(Clone)]
pub struct PyFitReport {
    inner: FitReport,
}

#[pymethods]
impl PyFitReport {
    /// The report as `fit --json` prints it.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| DataError::new_err(e.to_string()))
    }

    /// The report as a dict: exactly `fit --json`'s object (through
    /// `json.loads` of the same serialisation).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.to_json()?,))
    }

    /// A report from `fit --json` output (or a `brdfkit batch` journal line).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        serde_json::from_str(text)
            .map(|inner| PyFitReport { inner })
            .map_err(|e| ParseError::new_err(format!("fit report JSON: {e}")))
    }

    /// The fitted model, ready to evaluate.
    #[getter]
    fn material(&self) -> PyMaterial {
        PyMaterial {
            inner: self.inner.material.clone(),
        }
    }

    /// The model's name.
    #[getter]
    fn model(&self) -> &'static str {
        self.inner.model.name()
    }

    /// Whether the fit converged.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged
    }

    /// The metric's RMSE.
    #[getter]
    fn metric_rmse(&self) -> f64 {
        self.inner.error.metric_rmse
    }

    fn __repr__(&self) -> String {
        format!(
            "FitReport({}, metric_rmse={:e}, converged={})",
            self.inner.model, self.inner.error.metric_rmse, self.inner.converged
        )
    }
}

/// Fit settings converted once from Python's keyword arguments.
struct Settings {
    config: FitConfig,
    load: LoadOptions,
}

fn settings(
    models: &[ModelKind],
    metric: &str,
    fix: &str,
    max_theta_deg: Option<f64>,
    solver: &str,
    lobes: usize,
    merl_cell: &str,
) -> PyResult<Settings> {
    let tables: Vec<_> = models.iter().map(|m| m.params()).collect();
    let config = FitConfig {
        metric: Metric::parse(metric).map_err(to_py)?,
        solver: SolverKind::parse(solver).map_err(to_py)?,
        fixed: Fixed::parse(fix, &tables).map_err(to_py)?,
        lobes,
        ..FitConfig::default()
    };
    let max_theta = match max_theta_deg {
        Some(d) if !(d > 0.0 && d <= 90.0) => {
            return Err(ParamError::new_err(format!(
                "parameter `max_theta_deg`: {d} is not in (0, 90] degrees"
            )))
        }
        d => d.map(f64::to_radians),
    };
    Ok(Settings {
        config,
        load: LoadOptions {
            max_theta,
            merl_cell: MerlCell::parse(merl_cell).map_err(to_py)?,
        },
    })
}

fn models_of(names: Vec<String>) -> PyResult<Vec<ModelKind>> {
    names
        .iter()
        .map(|m| ModelKind::parse(m).map_err(to_py))
        .collect()
}

/// An input: a path (str or os.PathLike) or a SampleSet.
fn input_of(obj: &Bound<'_, PyAny>, index: usize) -> PyResult<Input> {
    if let Ok(s) = obj.downcast::<PySampleSet>() {
        return Ok(Input::Samples {
            name: format!("<samples {index}>"),
            samples: s.get().inner.clone(),
        });
    }
    let p: PathBuf = obj.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "input {index}: expected a path or a SampleSet, got {}",
            obj.get_type()
                .name()
                .map_or_else(|_| "?".to_string(), |n| n.to_string())
        ))
    })?;
    Ok(Input::Path(p))
}

/// Loads a table from any format the CLI reads.
#[pyfunction]
#[pyo3(signature = (path, max_theta_deg=None, merl_cell="lower"))]
fn load(
    py: Python<'_>,
    path: PathBuf,
    max_theta_deg: Option<f64>,
    merl_cell: &str,
) -> PyResult<PySampleSet> {
    let s = settings(&[], "l2", "", max_theta_deg, "brent", 1, merl_cell)?;
    let t = py
        .allow_threads(|| load_samples(&path, &s.load))
        .map_err(to_py)?;
    Ok(PySampleSet { inner: Arc::new(t) })
}

/// Fits one model (see the Python docstring).
#[pyfunction]
#[pyo3(signature = (samples, model, metric="l2", fix=None, max_theta_deg=None, solver="brent", lobes=1, merl_cell="lower"))]
#[allow(clippy::too_many_arguments)]
fn fit(
    py: Python<'_>,
    samples: &Bound<'_, PyAny>,
    model: &str,
    metric: &str,
    fix: Option<&Bound<'_, PyAny>>,
    max_theta_deg: Option<f64>,
    solver: &str,
    lobes: usize,
    merl_cell: &str,
) -> PyResult<PyFitReport> {
    let kind = ModelKind::parse(model).map_err(to_py)?;
    let s = settings(
        &[kind],
        metric,
        &fix_text(fix)?,
        max_theta_deg,
        solver,
        lobes,
        merl_cell,
    )?;
    brdfkit::fit::validate(kind, &s.config).map_err(to_py)?;
    let input = input_of(samples, 0)?;
    let mut records = py.allow_threads(|| batch::fit_input(&input, &[kind], &s.config, &s.load));
    let r = records
        .pop()
        .ok_or_else(|| FitError::new_err("fit failed: no result"))?;
    r.result.map(|inner| PyFitReport { inner }).map_err(to_py)
}

/// Fits several models to one table (see the Python docstring).
#[pyfunction]
#[pyo3(signature = (samples, models=vec!["lambert".to_string(), "phong".to_string(), "cook-torrance".to_string()], metric="l2", fix=None, max_theta_deg=None, solvers=vec!["brent".to_string(), "nelder-mead".to_string()], lobes=1, merl_cell="lower"))]
#[allow(clippy::too_many_arguments)]
fn compare(
    py: Python<'_>,
    samples: &Bound<'_, PyAny>,
    models: Vec<String>,
    metric: &str,
    fix: Option<&Bound<'_, PyAny>>,
    max_theta_deg: Option<f64>,
    solvers: Vec<String>,
    lobes: usize,
    merl_cell: &str,
) -> PyResult<Vec<PyFitReport>> {
    let kinds = models_of(models)?;
    let s = settings(
        &kinds,
        metric,
        &fix_text(fix)?,
        max_theta_deg,
        "brent",
        lobes,
        merl_cell,
    )?;
    let solvers = solvers
        .iter()
        .map(|x| SolverKind::parse(x).map_err(to_py))
        .collect::<PyResult<Vec<_>>>()?;
    let table = match input_of(samples, 0)? {
        Input::Path(p) => Arc::new(
            py.allow_threads(|| load_samples(&p, &s.load))
                .map_err(to_py)?,
        ),
        Input::Samples { samples, .. } => match s.load.max_theta {
            Some(t) => Arc::new(samples.with_max_theta(t)),
            None => samples,
        },
    };
    let reports = py
        .allow_threads(|| brdfkit::fit::compare(&table, &kinds, &solvers, &s.config))
        .map_err(to_py)?;
    Ok(reports
        .into_iter()
        .map(|inner| PyFitReport { inner })
        .collect())
}

/// Synthetic samples of a material (see the Python docstring).
#[pyfunction]
#[pyo3(signature = (material, samples=10000, scheme="uniform", noise=0.0, additive_noise=0.0, outliers=0.0, seed=1))]
#[allow(clippy::too_many_arguments)]
fn synth(
    py: Python<'_>,
    material: &PyMaterial,
    samples: usize,
    scheme: &str,
    noise: f64,
    additive_noise: f64,
    outliers: f64,
    seed: u64,
) -> PyResult<PySampleSet> {
    for (name, v) in [
        ("noise", noise),
        ("additive_noise", additive_noise),
        ("outliers", outliers),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(ParamError::new_err(format!(
                "parameter `{name}`: {v} is not a finite number ≥ 0"
            )));
        }
    }
    if outliers > 1.0 {
        return Err(ParamError::new_err(format!(
            "parameter `outliers`: {outliers} is not a fraction in [0, 1]"
        )));
    }
    if samples == 0 {
        return Err(ParamError::new_err(
            "parameter `samples`: 0: at least 1 direction pair is needed",
        ));
    }
    let config = SynthConfig {
        samples,
        scheme: Scheme::parse(scheme).map_err(to_py)?,
        noise: Noise {
            multiplicative: noise,
            additive: additive_noise,
            outliers,
        },
        seed,
        channels: None,
        merl_cell: Default::default(),
    };
    let m = &material.inner;
    let s = py.allow_threads(|| synthesize(m, &config)).map_err(to_py)?;
    Ok(PySampleSet { inner: Arc::new(s) })
}

/// One fit per (input, model), input-major; each item is a FitReport or
/// (exception class name, message).
#[pyfunction]
#[pyo3(signature = (inputs, models, metric="l2", fix=None, max_theta_deg=None, solver="brent", lobes=1, merl_cell="lower"))]
#[allow(clippy::too_many_arguments)]
fn _fit_many(
    py: Python<'_>,
    inputs: Vec<Bound<'_, PyAny>>,
    models: Vec<String>,
    metric: &str,
    fix: Option<&Bound<'_, PyAny>>,
    max_theta_deg: Option<f64>,
    solver: &str,
    lobes: usize,
    merl_cell: &str,
) -> PyResult<Vec<PyObject>> {
    let kinds = models_of(models)?;
    let s = settings(
        &kinds,
        metric,
        &fix_text(fix)?,
        max_theta_deg,
        solver,
        lobes,
        merl_cell,
    )?;
    batch::check_settings(&kinds, &s.config).map_err(to_py)?;
    let inputs = inputs
        .iter()
        .enumerate()
        .map(|(i, o)| input_of(o, i))
        .collect::<PyResult<Vec<_>>>()?;
    let out = py.allow_threads(|| batch::fit_many_with(&inputs, &kinds, &s.config, &s.load));
    out.into_iter()
        .map(|r| match r {
            Ok(inner) => Ok(Py::new(py, PyFitReport { inner })?.into_any()),
            Err(e) => Ok((kind_name(&e), e.to_string())
                .into_pyobject(py)?
                .into_any()
                .unbind()),
        })
        .collect()
}

/// The canonical model name and the journal's settings key for `model`.
#[pyfunction]
#[pyo3(signature = (model, models, metric="l2", fix=None, max_theta_deg=None, solver="brent", lobes=1, merl_cell="lower"))]
#[allow(clippy::too_many_arguments)]
fn _settings_key(
    model: &str,
    models: Vec<String>,
    metric: &str,
    fix: Option<&Bound<'_, PyAny>>,
    max_theta_deg: Option<f64>,
    solver: &str,
    lobes: usize,
    merl_cell: &str,
) -> PyResult<(&'static str, String)> {
    let kinds = models_of(models)?;
    let kind = ModelKind::parse(model).map_err(to_py)?;
    let s = settings(
        &kinds,
        metric,
        &fix_text(fix)?,
        max_theta_deg,
        solver,
        lobes,
        merl_cell,
    )?;
    batch::check_settings(&kinds, &s.config).map_err(to_py)?;
    Ok((kind.name(), batch::settings_key(kind, &s.config, &s.load)))
}

/// The SHA-256 of an input (a file's bytes, or a SampleSet's columns);
/// `None` for a file that cannot be read.
#[pyfunction]
fn _input_sha256(py: Python<'_>, input: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
    match input_of(input, 0)? {
        Input::Samples { samples, .. } => Ok(Some(batch::samples_sha256(&samples))),
        Input::Path(p) => Ok(py
            .allow_threads(|| brdfkit::measured::read_input(&p))
            .ok()
            .map(|b| batch::sha256_hex(&b))),
    }
}

/// The (sha256, model, settings) key of a journal line that records a fit.
#[pyfunction]
fn _line_key(line: &str) -> Option<(String, String, String)> {
    batch::parse_key(line.as_bytes())
}

/// One (input, model) fit as a journal line: (line, None) for a fit,
/// (line, exception class name) for a failure. The Dask worker's task.
#[pyfunction]
#[pyo3(signature = (input, model, models, metric="l2", fix=None, max_theta_deg=None, solver="brent", lobes=1, merl_cell="lower"))]
#[allow(clippy::too_many_arguments)]
fn _fit_record(
    py: Python<'_>,
    input: &Bound<'_, PyAny>,
    model: &str,
    models: Vec<String>,
    metric: &str,
    fix: Option<&Bound<'_, PyAny>>,
    max_theta_deg: Option<f64>,
    solver: &str,
    lobes: usize,
    merl_cell: &str,
) -> PyResult<(String, Option<&'static str>)> {
    let kinds = models_of(models)?;
    let kind = ModelKind::parse(model).map_err(to_py)?;
    let s = settings(
        &kinds,
        metric,
        &fix_text(fix)?,
        max_theta_deg,
        solver,
        lobes,
        merl_cell,
    )?;
    let input = input_of(input, 0)?;
    let mut rs = py.allow_threads(|| batch::fit_input(&input, &[kind], &s.config, &s.load));
    let r = rs
        .pop()
        .ok_or_else(|| FitError::new_err("fit failed: no result"))?;
    let line = r.to_line().map_err(to_py)?;
    Ok((line, r.result.as_ref().err().map(kind_name)))
}

/// The compiled module.
#[pymodule]
fn _brdfkit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PySampleSet>()?;
    m.add_class::<PyMaterial>()?;
    m.add_class::<PyFitReport>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(synth, m)?)?;
    m.add_function(wrap_pyfunction!(_fit_many, m)?)?;
    m.add_function(wrap_pyfunction!(_settings_key, m)?)?;
    m.add_function(wrap_pyfunction!(_input_sha256, m)?)?;
    m.add_function(wrap_pyfunction!(_line_key, m)?)?;
    m.add_function(wrap_pyfunction!(_fit_record, m)?)?;
    m.add("BrdfkitError", py.get_type::<BrdfkitError>())?;
    m.add("ParamError", py.get_type::<ParamError>())?;
    m.add("ParseError", py.get_type::<ParseError>())?;
    m.add("DataError", py.get_type::<DataError>())?;
    m.add("FitError", py.get_type::<FitError>())?;
    m.add("BrdfkitOSError", py.get_type::<BrdfkitOSError>())?;
    m.add("MONO_WAVELENGTH_NM", MONO_WAVELENGTH_NM)?;
    m.add("RGB_WAVELENGTHS_NM", RGB_WAVELENGTHS_NM.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
