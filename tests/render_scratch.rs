use brdfkit::render::*;
use brdfkit::Material;
use brdfkit::fit::*;
use brdfkit::models::ModelKind;
#[test]
fn scratch() {
    let d = std::path::Path::new("/tmp/rk/rep");
    let _ = std::fs::remove_dir_all(d);
    let truth = Material::from_args("cook-torrance", "rho_d=0.1:0.15:0.3,rho_s=0.6,m=0.2,f0=0.05").unwrap();
    for scheme in ["gonio", "uniform"] {
    let samples = synth::synthesize(&truth, &synth::SynthConfig { samples: 4000, scheme: synth::Scheme::parse(scheme).unwrap(), ..Default::default() }).unwrap();
    let reports = compare(&samples, &ModelKind::ALL, &SolverKind::ALL, &FitConfig::default()).unwrap();
    let t = std::time::Instant::now();
    write_compare_report_with(&d.join(scheme), &samples, Some(truth.as_brdf()), &reports, &ReportOptions::default(), &mut |a,b,c| eprintln!("{a}/{b} {c} {:?}", t.elapsed())).unwrap();
    }
}
