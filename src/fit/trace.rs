//! Error against run time: (elapsed seconds, metric RMSE) after each
//! iteration of a fit, recorded by an argmin observer with its own clock
//! (argmin's cumulative time lags one iteration inside an observer).

use argmin::core::observers::Observe;
use argmin::core::{State, KV};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// A shared trace of one fit.
#[derive(Clone)]
pub(crate) struct Trace {
    start: Instant,
    points: Arc<Mutex<Vec<[f64; 2]>>>,
    /// SSE → RMSE: divide by this and take the square root.
    denom: f64,
}

impl Trace {
    /// A trace timed from `start`; `denom` is Σ w times the channel count.
    pub fn new(start: Instant, denom: f64) -> Self {
        Trace {
            start,
            points: Arc::new(Mutex::new(Vec::new())),
            denom: denom.max(f64::MIN_POSITIVE),
        }
    }

    /// Records the best error so far after an iteration whose best SSE is
    /// `sse` (the search's points: a subsample's estimate on large tables).
    pub fn push(&self, sse: f64) {
        let rmse = (sse.max(0.0) / self.denom).sqrt();
        if let Ok(mut p) = self.points.lock() {
            let best = p.last().map_or(f64::INFINITY, |l| l[1]);
            p.push([self.start.elapsed().as_secs_f64(), rmse.min(best)]);
        }
    }

    /// Records the fit's final metric RMSE, as reported.
    pub fn finish(&self, metric_rmse: f64) {
        if let Ok(mut p) = self.points.lock() {
            p.push([self.start.elapsed().as_secs_f64(), metric_rmse]);
        }
    }

    /// The points so far.
    pub fn points(&self) -> Vec<[f64; 2]> {
        self.points.lock().map(|p| p.clone()).unwrap_or_default()
    }
}

impl<I: State<Float = f64>> Observe<I> for Trace {
    fn observe_iter(&mut self, state: &I, _kv: &KV) -> Result<(), argmin::core::Error> {
        self.push(state.get_best_cost());
        Ok(())
    }
}
