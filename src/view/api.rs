//! The explorer's routes: one request in, one response out.
//!
//! | method | path | answer |
//! | --- | --- | --- |
//! | GET | `/`, `/view.js`, `/view.css` | the page (embedded in the binary) |
//! | GET | `/api/datasets` | `[{id, name, format, samples, channels, tabulated, metric, slice_theta_i_deg, failed}]` |
//! | GET | `/api/models` | every family's parameter table: `[{name, params: [{name, role, range, open_below, search, log, meaning, choices}]}]` |
//! | GET | `/api/fits?dataset=ID` | the dataset's fit reports, as `fit --json` writes them (each has its `material`) |
//! | GET | `/api/sphere.png?material=JSON&light=x,y,z[&exposure=EV][&size=N]` | the material's sphere (PNG, sRGB) |
//! | GET | `/api/sphere.png?dataset=ID&light=x,y,z[…]` | the data's sphere (gridded tables only) |
//! | GET | `/api/slice.svg?dataset=ID[&theta_i=DEG][&scale=linear\|log][&material=JSON]` | the incidence-plane slice: data points, the table's curve, every fit and the material as `current` |
//! | GET | `/api/error_time.svg?dataset=ID` | the fits' error against run time |
//! | POST | `/api/error?dataset=ID` (body: material JSON) | `{dataset, metric, error: {metric_rmse, rmse, relative_rmse, max_abs}}` |
//!
//! `dataset` may be left out when the server has one dataset. A bad request
//! gets status 400 (404 for an unknown path, 405 for a wrong method) and a
//! JSON body `{"error": "…", "field": "…"}` naming the field at fault.
//! Paths are matched exactly, never mapped to files: nothing outside the
//! embedded page and the given datasets can be read.

use super::query::{self, QueryError};
use super::{sphere_png, Dataset, Session, SphereView};
use crate::fit::report::channels_json;
use crate::models::{Material, ModelKind};
use crate::render::plot::{
    error_vs_time_svg, incidence_plane_slices, polar_slices_svg, slice_angles, PolarScale,
};
use crate::{bases::Role, Brdf};
use glam::DVec3;
use serde_json::{json, Value};

const INDEX_HTML: &str = include_str!("../../assets/view/index.html");
const VIEW_JS: &str = include_str!("../../assets/view/view.js");
const VIEW_CSS: &str = include_str!("../../assets/view/view.css");

/// The longest material JSON accepted (bytes), in a query or a body.
pub const MAX_MATERIAL_BYTES: usize = 64 * 1024;

/// The most models a sum material may hold.
pub const MAX_SUM_PARTS: usize = 8;

/// The largest sphere side in pixels.
pub const MAX_SPHERE_SIZE: usize = 1024;

/// An answer: status, content type and body.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Response {
    /// HTTP status code.
    pub status: u16,
    /// The `Content-Type` header.
    pub content_type: &'static str,
    /// The body.
    pub body: Vec<u8>,
}

impl Response {
    fn ok(content_type: &'static str, body: impl Into<Vec<u8>>) -> Self {
        Response {
            status: 200,
            content_type,
            body: body.into(),
        }
    }

    fn json(v: &Value) -> Self {
        Response::ok("application/json", v.to_string())
    }

    /// A JSON error `{"error": reason, "field": field}` with `status`.
    #[must_use]
    pub fn error(status: u16, field: &str, reason: &str) -> Self {
        Response {
            status,
            content_type: "application/json",
            body: json!({"error": reason, "field": field})
                .to_string()
                .into_bytes(),
        }
    }
}

/// A failed request: status, field and reason.
struct Bad(u16, String, String);

impl Bad {
    fn field(field: &str, reason: impl Into<String>) -> Self {
        Bad(400, field.to_string(), reason.into())
    }
}

impl From<QueryError> for Bad {
    fn from(e: QueryError) -> Self {
        Bad(400, e.field, e.reason)
    }
}

type Answer = std::result::Result<Response, Bad>;

/// Answers one request: `method` (`GET`, `POST`), `url` (the request target,
/// path and query) and `body`.
#[must_use]
pub fn handle(session: &Session, method: &str, url: &str, body: &[u8]) -> Response {
    let (path, q) = url.split_once('?').unwrap_or((url, ""));
    let want = |m: &str| -> Result<(), Bad> {
        if method == m {
            Ok(())
        } else {
            Err(Bad(
                405,
                "method".into(),
                format!("{path} takes {m}, not {method}"),
            ))
        }
    };
    let r = match path {
        "/" | "/index.html" => {
            want("GET").map(|()| Response::ok("text/html; charset=utf-8", INDEX_HTML))
        }
        "/view.js" => want("GET").map(|()| Response::ok("text/javascript; charset=utf-8", VIEW_JS)),
        "/view.css" => want("GET").map(|()| Response::ok("text/css; charset=utf-8", VIEW_CSS)),
        "/api/datasets" => want("GET").and_then(|()| datasets(session, q)),
        "/api/models" => want("GET").and_then(|()| models(q)),
        "/api/fits" => want("GET").and_then(|()| fits(session, q)),
        "/api/sphere.png" => want("GET").and_then(|()| sphere(session, q)),
        "/api/slice.svg" => want("GET").and_then(|()| slice(session, q)),
        "/api/error_time.svg" => want("GET").and_then(|()| error_time(session, q)),
        "/api/error" => want("POST").and_then(|()| error(session, q, body)),
        _ => Err(Bad(
            404,
            "path".into(),
            "no such page or endpoint (see the README's API section)".into(),
        )),
    };
    r.unwrap_or_else(|Bad(status, field, reason)| Response::error(status, &field, &reason))
}

fn get<'a>(params: &'a [(String, String)], name: &str) -> Option<&'a str> {
    params
        .iter()
        .find(|(k, _)| k == name)
        .map(|(_, v)| v.as_str())
}

/// The dataset named by `dataset`, or the only one.
fn dataset<'a>(session: &'a Session, params: &[(String, String)]) -> Result<&'a Dataset, Bad> {
    match get(params, "dataset") {
        Some(id) => session.get(id).ok_or_else(|| {
            Bad::field(
                "dataset",
                format!(
                    "no dataset with this id (GET /api/datasets lists {})",
                    session.datasets.len()
                ),
            )
        }),
        None => match session.datasets.as_slice() {
            [only] => Ok(only),
            _ => Err(Bad::field(
                "dataset",
                "required: the server has several datasets",
            )),
        },
    }
}

fn datasets(session: &Session, q: &str) -> Answer {
    query::parse(q, &[])?;
    let list: Vec<Value> = session
        .datasets
        .iter()
        .map(|d| {
            json!({
                "id": d.id,
                "name": d.name,
                "format": d.format.name(),
                "samples": d.samples.len(),
                "channels": channels_json(d.samples.channels()),
                "tabulated": d.table.is_some(),
                "metric": d.metric.name(),
                "slice_theta_i_deg": slice_angles(&d.samples, 6)
                    .iter()
                    .map(|t| (t.to_degrees() * 1e6).round() / 1e6)
                    .collect::<Vec<_>>(),
                "failed": d.failed.iter().map(|(k, e)| json!({"model": k.name(), "error": e})).collect::<Vec<_>>(),
            })
        })
        .collect();
    Ok(Response::json(&Value::Array(list)))
}

fn models(q: &str) -> Answer {
    query::parse(q, &[])?;
    let list: Vec<Value> = ModelKind::ALL
        .iter()
        .map(|k| {
            let params: Vec<Value> = k
                .params()
                .iter()
                .map(|p| {
                    let role = match p.role {
                        Role::Coefficient => "coefficient",
                        Role::Shape => "shape",
                        Role::Mix => "mix",
                        Role::Constant => "constant",
                        Role::Choice(_) => "choice",
                    };
                    json!({
                        "name": p.name,
                        "role": role,
                        "range": [p.range.0, p.range.1],
                        "open_below": p.open_below,
                        "search": [p.search.0, p.search.1],
                        "log": p.log,
                        "meaning": p.meaning,
                        "choices": p.choices(),
                    })
                })
                .collect();
            json!({"name": k.name(), "params": params})
        })
        .collect();
    Ok(Response::json(&Value::Array(list)))
}

fn fits(session: &Session, q: &str) -> Answer {
    let p = query::parse(q, &["dataset"])?;
    let d = dataset(session, &p)?;
    let v = serde_json::to_value(&d.fits).map_err(|e| Bad(500, "fits".into(), e.to_string()))?;
    Ok(Response::json(&v))
}

/// The material in `text`: JSON, at most [`MAX_MATERIAL_BYTES`], a sum of at
/// most [`MAX_SUM_PARTS`] models.
fn material(text: &str, field: &str) -> Result<Material, Bad> {
    if text.len() > MAX_MATERIAL_BYTES {
        return Err(Bad::field(
            field,
            format!("longer than {MAX_MATERIAL_BYTES} bytes"),
        ));
    }
    let m: Material = serde_json::from_str(text)
        .map_err(|e| Bad::field(field, format!("not a material JSON: {e}")))?;
    fn leaves(m: &Material) -> usize {
        match m {
            Material::Sum(s) => s.parts().iter().map(leaves).sum(),
            _ => 1,
        }
    }
    if leaves(&m) > MAX_SUM_PARTS {
        return Err(Bad::field(
            field,
            format!("a sum of more than {MAX_SUM_PARTS} models"),
        ));
    }
    Ok(m)
}

fn number(params: &[(String, String)], name: &str) -> Result<Option<f64>, Bad> {
    get(params, name)
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| Bad::field(name, format!("`{}` is not a finite number", clip(s))))
        })
        .transpose()
}

fn clip(s: &str) -> String {
    let mut t: String = s.chars().take(40).collect();
    if t.len() < s.len() {
        t.push('…');
    }
    t
}

fn sphere_view(p: &[(String, String)]) -> Result<SphereView, Bad> {
    let mut v = SphereView::default();
    if let Some(s) = get(p, "light") {
        let xs: Vec<f64> = s
            .split(',')
            .map(|c| c.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect::<Option<Vec<_>>>()
            .filter(|xs| xs.len() == 3)
            .ok_or_else(|| {
                Bad::field(
                    "light",
                    format!("`{}` is not three finite numbers x,y,z", clip(s)),
                )
            })?;
        let l = DVec3::new(xs[0], xs[1], xs[2]);
        if l.length_squared() < 1e-24 || !l.length_squared().is_finite() {
            return Err(Bad::field(
                "light",
                "the direction has zero (or too large) length",
            ));
        }
        v.light = l;
    }
    if let Some(e) = number(p, "exposure")? {
        if !(-20.0..=20.0).contains(&e) {
            return Err(Bad::field(
                "exposure",
                format!("{e} is outside [-20, 20] stops"),
            ));
        }
        v.exposure = e;
    }
    if let Some(s) = get(p, "size") {
        v.size = s
            .trim()
            .parse::<usize>()
            .ok()
            .filter(|n| (16..=MAX_SPHERE_SIZE).contains(n))
            .ok_or_else(|| {
                Bad::field(
                    "size",
                    format!("`{}` is not an integer in 16..={MAX_SPHERE_SIZE}", clip(s)),
                )
            })?;
    }
    Ok(v)
}

fn sphere(session: &Session, q: &str) -> Answer {
    let p = query::parse(q, &["material", "dataset", "light", "exposure", "size"])?;
    let view = sphere_view(&p)?;
    let png =
        match (get(&p, "material"), get(&p, "dataset")) {
            (Some(_), Some(_)) => return Err(Bad::field(
                "material",
                "give either material (a model's sphere) or dataset (the data's sphere), not both",
            )),
            (Some(m), None) => sphere_png(&material(m, "material")?, &view),
            (None, Some(_)) => {
                let d = dataset(session, &p)?;
                let Some(t) = &d.table else {
                    return Err(Bad::field(
                        "dataset",
                        format!(
                            "{} is scattered samples ({}), not a gridded table: no data sphere",
                            d.name,
                            d.format.name()
                        ),
                    ));
                };
                sphere_png(t.as_ref(), &view)
            }
            (None, None) => {
                return Err(Bad::field(
                    "material",
                    "missing (or give dataset for the data's sphere)",
                ))
            }
        };
    png.map(|b| Response::ok("image/png", b))
        .map_err(|e| Bad(500, "sphere".into(), e.to_string()))
}

fn slice(session: &Session, q: &str) -> Answer {
    let p = query::parse(q, &["dataset", "theta_i", "scale", "material"])?;
    let d = dataset(session, &p)?;
    let ti = match number(&p, "theta_i")? {
        Some(t) if (0.0..=89.0).contains(&t) => t.to_radians(),
        Some(t) => {
            return Err(Bad::field(
                "theta_i",
                format!("{t} is outside [0, 89] degrees"),
            ))
        }
        None => slice_angles(&d.samples, 6).first().copied().unwrap_or(0.0),
    };
    let scale = match get(&p, "scale").unwrap_or("linear") {
        "linear" => PolarScale::Linear,
        "log" => PolarScale::Log,
        s => {
            return Err(Bad::field(
                "scale",
                format!("`{}` is not linear or log", clip(s)),
            ))
        }
    };
    let current = get(&p, "material")
        .map(|m| material(m, "material"))
        .transpose()?;
    let mut curves: Vec<(String, &dyn Brdf)> = d
        .fits
        .iter()
        .map(|r| (r.model.name().to_string(), &r.material as &dyn Brdf))
        .collect();
    if let Some(m) = &current {
        curves.push(("current".to_string(), m as &dyn Brdf));
    }
    let slices = incidence_plane_slices(&d.samples, d.table.as_deref(), &curves, &[ti]);
    let svg =
        polar_slices_svg(&slices, scale).map_err(|e| Bad(500, "slice".into(), e.to_string()))?;
    Ok(Response::ok("image/svg+xml", svg))
}

fn error_time(session: &Session, q: &str) -> Answer {
    let p = query::parse(q, &["dataset"])?;
    let d = dataset(session, &p)?;
    let svg =
        error_vs_time_svg(&d.fits).map_err(|e| Bad(500, "error_time".into(), e.to_string()))?;
    Ok(Response::ok("image/svg+xml", svg))
}

fn error(session: &Session, q: &str, body: &[u8]) -> Answer {
    let p = query::parse(q, &["dataset"])?;
    let d = dataset(session, &p)?;
    let text = std::str::from_utf8(body).map_err(|_| Bad::field("body", "not UTF-8"))?;
    if text.trim().is_empty() {
        return Err(Bad::field("body", "empty: send a material JSON"));
    }
    let m = material(text, "body")?;
    let e = crate::fit::errors(&m, &d.samples, d.metric);
    Ok(Response::json(&json!({
        "dataset": d.id,
        "metric": d.metric.name(),
        "error": e,
    })))
}
