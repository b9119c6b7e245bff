//! Profiling helper: one specular 100k-ray trace into the 20k keyhole, repeated.
//! `cargo run --release -p optics --example profile_trace -- [reps] [bvh|parry]`
use optics::synthetic::Capillary;
use optics::{Backend, LaserBeam, Scene, SceneOptions, SurfaceOptics, TraceConfig, TraceResult};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let reps: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let backend = if args.get(2).map(String::as_str) == Some("parry") { Backend::Parry } else { Backend::Bvh };
    let al = materials::MaterialRegistry::with_builtins().get("Al").expect("Al is built in");
    let surface = SurfaceOptics::from_material(al.as_ref(), 1070e-9).expect("Al has n, k at 1070 nm");
    let mesh = Capillary::default().with_triangle_count(20_000).mesh();
    let scene = Scene::new(mesh.vertices, mesh.triangles, surface, SceneOptions { backend, ..Default::default() }).expect("valid mesh");
    let beam = LaserBeam::gaussian(1000.0, 1070e-9, 100e-6);
    let mut cfg = TraceConfig::specular(100_000);
    cfg.termination.max_reflections = 50;
    let mut r = TraceResult::new();
    for _ in 0..reps {
        let t = std::time::Instant::now();
        optics::trace_into(&scene, &beam, &cfg, 1, &mut r).expect("trace");
        let s = t.elapsed().as_secs_f64();
        println!("{:.3} s, {} segments, {:.2} M segments/s", s, r.segments, r.segments as f64 / s / 1e6);
    }
}
