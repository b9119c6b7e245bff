//! Cross-section PNG through the beam axis (the paper's Figs. 4, 6 and 8):
//! particles in the slab |y − y₀| < dx/2 drawn in the x–z plane, the melt
//! coloured by temperature, the solid in grey, and the capillary outline (the
//! capillary mesh cut by the plane y = y₀) in black.

use std::path::Path;

use nalgebra::Point3;
use plotters::prelude::*;

use super::charts::{ChartError, ensure_font};

/// What to draw.
#[derive(Clone, Copy, Debug)]
pub struct CrossSection<'a> {
    /// Particle positions in m.
    pub positions_m: &'a [Point3<f64>],
    /// Temperatures in K.
    pub temperature_k: &'a [f64],
    /// Liquid fractions.
    pub liquid_fraction: &'a [f64],
    /// The plane y = y₀ in m.
    pub y_m: f64,
    /// Particle spacing in m (slab thickness and marker size).
    pub spacing_m: f64,
    /// Colour scale (K): from `t_min_k` (e.g. the solidus) to `t_max_k`.
    pub t_min_k: f64,
    /// Upper end of the colour scale in K.
    pub t_max_k: f64,
    /// Capillary mesh vertices and triangles (may be empty).
    pub mesh_vertices: &'a [Point3<f64>],
    /// Triangles.
    pub mesh_triangles: &'a [[u32; 3]],
    /// Title.
    pub title: &'a str,
}

/// Segments of the mesh cut by the plane y = y₀, as ((x, z), (x, z)) in m.
pub fn plane_cut(vertices: &[Point3<f64>], triangles: &[[u32; 3]], y0: f64) -> Vec<((f64, f64), (f64, f64))> {
    let mut segs = Vec::new();
    for t in triangles {
        let p = t.map(|i| vertices[i as usize]);
        let mut hits: Vec<(f64, f64)> = Vec::with_capacity(2);
        for k in 0..3 {
            let (a, b) = (p[k], p[(k + 1) % 3]);
            let (da, db) = (a.y - y0, b.y - y0);
            if (da < 0.0) != (db < 0.0) {
                let s = da / (da - db);
                hits.push((a.x + s * (b.x - a.x), a.z + s * (b.z - a.z)));
            }
        }
        if hits.len() == 2 {
            segs.push((hits[0], hits[1]));
        }
    }
    segs
}

/// A blue → red colour for s ∈ [0, 1] (perceptually ordered "jet"-like ramp).
fn heat_colour(s: f64) -> RGBColor {
    let s = s.clamp(0.0, 1.0);
    let r = (1.5 - (4.0 * s - 3.0).abs()).clamp(0.0, 1.0);
    let g = (1.5 - (4.0 * s - 2.0).abs()).clamp(0.0, 1.0);
    let b = (1.5 - (4.0 * s - 1.0).abs()).clamp(0.0, 1.0);
    RGBColor((255.0 * r) as u8, (255.0 * g) as u8, (255.0 * b) as u8)
}

/// Draws the cross-section into `path` (PNG, 1100 × 700 px).
pub fn plot_cross_section(path: &Path, c: &CrossSection) -> Result<(), ChartError> {
    ensure_font();
    let err = |e: &dyn std::fmt::Display| ChartError { path: path.display().to_string(), message: e.to_string() };
    let n = c.positions_m.len();
    if c.temperature_k.len() != n || c.liquid_fraction.len() != n {
        return Err(err(&"temperature and liquid fraction need one value per particle"));
    }
    let slab: Vec<usize> = (0..n).filter(|&i| (c.positions_m[i].y - c.y_m).abs() < 0.5 * c.spacing_m).collect();
    if slab.is_empty() {
        return Err(err(&format!("no particles within {} m of the plane y = {} m", 0.5 * c.spacing_m, c.y_m)));
    }
    let mm = 1e3;
    let (mut x0, mut x1, mut z0, mut z1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &i in &slab {
        let p = c.positions_m[i];
        x0 = x0.min(p.x);
        x1 = x1.max(p.x);
        z0 = z0.min(p.z);
        z1 = z1.max(p.z);
    }
    let pad = c.spacing_m;
    let (x0, x1, z0, z1) = ((x0 - pad) * mm, (x1 + pad) * mm, (z0 - pad) * mm, (z1 + 2.0 * pad) * mm);
    let (w, h) = (1100u32, 700u32);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (main, bar) = root.split_horizontally(w - 120);
    let mut chart = ChartBuilder::on(&main)
        .caption(c.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, z0..z1)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().disable_mesh().x_desc("x (mm)").y_desc("z (mm)").label_style(("sans-serif", 15)).draw().map_err(|e| err(&e))?;
    // marker size in pixels from the data-to-pixel scale
    let px_per_mm = (w as f64 - 200.0) / (x1 - x0);
    let size = ((c.spacing_m * mm * px_per_mm * 0.5).ceil() as i32).max(1);
    let span = (c.t_max_k - c.t_min_k).max(1e-9);
    chart
        .draw_series(slab.iter().map(|&i| {
            let p = c.positions_m[i];
            let colour =
                if c.liquid_fraction[i] > 0.0 { heat_colour((c.temperature_k[i] - c.t_min_k) / span) } else { RGBColor(170, 170, 170) };
            Rectangle::new(
                [
                    (p.x * mm - size as f64 / px_per_mm, p.z * mm - size as f64 / px_per_mm),
                    (p.x * mm + size as f64 / px_per_mm, p.z * mm + size as f64 / px_per_mm),
                ],
                colour.filled(),
            )
        }))
        .map_err(|e| err(&e))?;
    let segs = plane_cut(c.mesh_vertices, c.mesh_triangles, c.y_m);
    chart
        .draw_series(segs.iter().map(|(a, b)| PathElement::new(vec![(a.0 * mm, a.1 * mm), (b.0 * mm, b.1 * mm)], BLACK.stroke_width(2))))
        .map_err(|e| err(&e))?;
    // colour bar
    let bar_h = h as i32 - 160;
    for k in 0..bar_h {
        let s = 1.0 - k as f64 / bar_h as f64;
        bar.draw(&Rectangle::new([(30, 80 + k), (60, 81 + k)], heat_colour(s).filled())).map_err(|e| err(&e))?;
    }
    let style = ("sans-serif", 14).into_font();
    bar.draw(&Text::new(format!("{:.0} K", c.t_max_k), (15, 60), style.clone())).map_err(|e| err(&e))?;
    bar.draw(&Text::new(format!("{:.0} K", c.t_min_k), (15, 85 + bar_h), style.clone())).map_err(|e| err(&e))?;
    bar.draw(&Text::new("solid: grey", (10, 110 + bar_h), style)).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_cut_of_a_vertical_square() {
        // two triangles spanning y ∈ [0, 1] at x = 0.5, z ∈ [0, 1]
        let v = [Point3::new(0.5, 0.0, 0.0), Point3::new(0.5, 1.0, 0.0), Point3::new(0.5, 1.0, 1.0), Point3::new(0.5, 0.0, 1.0)];
        let segs = plane_cut(&v, &[[0, 1, 2], [0, 2, 3]], 0.25);
        assert_eq!(segs.len(), 2);
        let total: f64 = segs.iter().map(|(a, b)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()).sum();
        assert!((total - 1.0).abs() < 1e-12, "cut length {total}");
    }

    #[test]
    fn draws_a_block_with_a_melt_spot() {
        let dx = 1e-5;
        let mut pos = Vec::new();
        let mut t = Vec::new();
        let mut fl = Vec::new();
        for i in 0..40 {
            for k in 0..20 {
                let p = Point3::new(i as f64 * dx, 0.0, -(k as f64) * dx);
                let r = ((p.x - 2e-4).powi(2) + p.z.powi(2)).sqrt();
                pos.push(p);
                t.push(2000.0 - 5e6 * r);
                fl.push(if r < 8e-5 { 1.0 } else { 0.0 });
            }
        }
        let dir = std::env::temp_dir().join(format!("keyhole-xsec-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("xsec.png");
        let c = CrossSection {
            positions_m: &pos,
            temperature_k: &t,
            liquid_fraction: &fl,
            y_m: 0.0,
            spacing_m: dx,
            t_min_k: 933.0,
            t_max_k: 2000.0,
            mesh_vertices: &[],
            mesh_triangles: &[],
            title: "test",
        };
        plot_cross_section(&f, &c).unwrap();
        assert!(std::fs::metadata(&f).unwrap().len() > 1000);
        let far = CrossSection { y_m: 1.0, ..c };
        assert!(plot_cross_section(&f, &far).unwrap_err().to_string().contains("no particles"));
    }
}
