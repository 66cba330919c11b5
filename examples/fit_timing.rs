//! Median fit time of one model on one table, the file read once:
//!
//!     cargo run --release --example fit_timing -- FILE MODEL [REPEATS] [k=v,…]
//!
//! Prints each run's `seconds` and the median (the fit alone: geometry
//! set-up, search, polish and error pass; reading excluded).

use brdfkit::bases::Fixed;
use brdfkit::fit::{fit, FitConfig};
use brdfkit::measured::{load_samples, LoadOptions};
use brdfkit::models::ModelKind;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [file, model, rest @ ..] = args.as_slice() else {
        return Err("usage: fit_timing FILE MODEL [REPEATS] [k=v,…]".into());
    };
    let repeats: usize = rest.first().map_or(Ok(7), |r| r.parse())?;
    let kind = ModelKind::parse(model)?;
    let config = FitConfig {
        fixed: Fixed::parse(rest.get(1).map_or("", String::as_str), &[kind.params()])?,
        ..FitConfig::default()
    };
    let samples = load_samples(file.as_ref(), &LoadOptions::default())?;
    let mut times = Vec::new();
    for _ in 0..repeats {
        let r = fit(&samples, kind, &config)?;
        println!(
            "{:.4} s  rmse {:.9e}  {:?}",
            r.seconds, r.error.rmse, r.params
        );
        times.push(r.seconds);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "median {:.4} s over {repeats} fits of {} samples",
        times[repeats / 2],
        samples.len()
    );
    Ok(())
}
