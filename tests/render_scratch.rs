use brdfkit::render::*;
use brdfkit::Material;
#[test]
fn scratch() {
    let d = std::path::Path::new("/tmp/rk");
    let _ = std::fs::remove_dir_all(d);
    seed_figures(d, true).unwrap();
    for (n, m, p) in [("phong", "phong", "rho_d=0.3:0.1:0.1,rho_s=0.4,f=60"), ("ct", "cook-torrance", "rho_d=0.05,rho_s=1,m=0.15,fresnel=conductor,eta=0.2:0.4:1.4,k=3.9:2.4:1.8"), ("lam", "lambert", "rho_d=0.8")] {
        let mat = Material::from_args(m, p).unwrap();
        let img = render_brdf_sphere(mat.as_brdf(), &SphereOptions{supersample:2, ..Default::default()});
        img.write_png(&d.join(format!("{n}.png")), true).unwrap();
    }
}
