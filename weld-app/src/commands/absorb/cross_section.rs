//! The capillary cross-section through the beam axis (the plane y = y₀),
//! coloured by absorbed irradiance — the paper's Fig. 3 — as a PNG.

use std::path::Path;

use optics::{Scene, TraceResult};
use plotters::prelude::*;

use crate::error::AppError;

/// One sliced triangle: (x₁, z₁), (x₂, z₂) in mm and its irradiance in W/m².
type Segment = ((f64, f64), (f64, f64), f64);

/// The segments where the mesh crosses the plane y = `y0_m`.
pub fn slice(scene: &Scene, irradiance: &[f64], y0_m: f64) -> Vec<Segment> {
    let mut out = Vec::new();
    for (t, tri) in scene.triangles().iter().enumerate() {
        let p = tri.map(|i| scene.vertices()[i as usize]);
        let d = p.map(|v| v.y - y0_m);
        let mut pts = Vec::with_capacity(2);
        for k in 0..3 {
            let (a, b) = (k, (k + 1) % 3);
            if (d[a] < 0.0) != (d[b] < 0.0) {
                let s = d[a] / (d[a] - d[b]);
                let q = p[a] + (p[b] - p[a]) * s;
                pts.push((q.x * 1e3, q.z * 1e3));
            }
        }
        if pts.len() == 2 {
            out.push((pts[0], pts[1], irradiance.get(t).copied().unwrap_or(0.0)));
        }
    }
    out
}

/// A perceptually ordered colour map (dark blue → red → yellow) for v ∈ [0, 1].
fn colour(v: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [20.0, 20.0, 90.0]),
        (0.25, [60.0, 60.0, 200.0]),
        (0.5, [200.0, 40.0, 120.0]),
        (0.75, [240.0, 120.0, 30.0]),
        (1.0, [250.0, 240.0, 60.0]),
    ];
    let v = v.clamp(0.0, 1.0);
    for w in STOPS.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if v <= b {
            let t = (v - a) / (b - a);
            let c = |i: usize| (ca[i] + t * (cb[i] - ca[i])).round() as u8;
            return RGBColor(c(0), c(1), c(2));
        }
    }
    RGBColor(250, 240, 60)
}

fn err(path: &Path, e: impl std::fmt::Display) -> AppError {
    AppError::Usage(format!("{}: could not draw the cross-section: {e}", path.display()))
}

/// Draws the cross-section PNG (written to a temporary file, then renamed).
pub fn plot(path: &Path, scene: &Scene, result: &TraceResult, title: &str, y0_m: f64) -> Result<(), AppError> {
    crate::output::charts::ensure_font();
    let segs = slice(scene, &result.irradiance_w_m2, y0_m);
    // Logarithmic colour scale over three decades below the largest value
    // (the tiny tip triangles reach far higher irradiance than the walls).
    let max_irr = segs.iter().map(|s| s.2).fold(0.0f64, f64::max).max(1e-300);
    let (lmax, decades) = (max_irr.log10(), 3.0);
    let level = |irr: f64| if irr > 0.0 { ((irr.log10() - lmax) / decades + 1.0).clamp(0.0, 1.0) } else { 0.0 };
    let (mut x0, mut x1, mut z0, mut z1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for ((ax, az), (bx, bz), _) in &segs {
        x0 = x0.min(*ax).min(*bx);
        x1 = x1.max(*ax).max(*bx);
        z0 = z0.min(*az).min(*bz);
        z1 = z1.max(*az).max(*bz);
    }
    if segs.is_empty() {
        return Err(err(path, format!("the mesh does not cross the plane y = {} mm", y0_m * 1e3)));
    }
    // Equal scales in x and z, a little margin.
    let pad = 0.05 * (z1 - z0).max(x1 - x0);
    let (z0, z1) = (z0 - pad, z1 + pad);
    let half = 0.5 * (z1 - z0) * 0.6;
    let xc = 0.5 * (x0 + x1);
    let (x0, x1) = ((xc - half).min(x0 - pad), (xc + half).max(x1 + pad));
    let tmp = path.with_file_name(format!(".{}.tmp.png", path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()));
    {
        let root = BitMapBackend::new(&tmp, (760, 900)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let (main, bar) = root.split_horizontally(560);
        let mut chart = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(x0..x1, z0..z1)
            .map_err(|e| err(path, e))?;
        chart
            .configure_mesh()
            .x_desc("x / mm")
            .y_desc("z / mm")
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(WHITE)
            .draw()
            .map_err(|e| err(path, e))?;
        for &((ax, az), (bx, bz), irr) in &segs {
            let c = colour(level(irr));
            chart.draw_series(std::iter::once(PathElement::new(vec![(ax, az), (bx, bz)], c.stroke_width(5)))).map_err(|e| err(path, e))?;
        }
        // Colour bar.
        let bar = bar.margin(60, 50, 20, 10);
        let mut cb = ChartBuilder::on(&bar)
            .y_label_area_size(0)
            .right_y_label_area_size(110)
            .build_cartesian_2d(0.0..1.0, (lmax - decades)..lmax)
            .map_err(|e| err(path, e))?;
        cb.configure_mesh()
            .disable_x_mesh()
            .disable_x_axis()
            .y_desc("log10 absorbed irradiance / (W/m2)")
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(|e| err(path, e))?;
        let n = 100;
        cb.draw_series((0..n).map(|i| {
            let a = lmax - decades + decades * i as f64 / n as f64;
            let b = lmax - decades + decades * (i + 1) as f64 / n as f64;
            Rectangle::new([(0.0, a), (1.0, b)], colour((i as f64 + 0.5) / n as f64).filled())
        }))
        .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| AppError::io(path, e))
}
