//! Particle-spacing estimate: the median nearest-neighbour distance.

use nalgebra::Point3;

use crate::grid::Grid;

/// Median distance from a point to its nearest other point (exact duplicates ignored), over at
/// most 20,000 points taken at a fixed stride (deterministic). `None` if fewer than two distinct
/// points or a coordinate is not finite.
///
/// ```
/// use surface_recon::estimate_spacing;
/// use surface_recon::nalgebra::Point3;
/// let pts: Vec<_> = (0..100).map(|i| Point3::new((i % 10) as f64 * 0.5, (i / 10) as f64 * 0.5, 7.0)).collect();
/// assert!((estimate_spacing(&pts).unwrap() - 0.5).abs() < 1e-12);
/// ```
pub fn estimate_spacing(points: &[Point3<f64>]) -> Option<f64> {
    if points.len() < 2 || points.iter().any(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite())) {
        return None;
    }
    let o = points[0];
    let pos: Vec<[f64; 3]> = points.iter().map(|p| [p.x - o.x, p.y - o.y, p.z - o.z]).collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &pos {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let diag = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();
    if diag == 0.0 {
        return None;
    }
    // Start from the spacing of points spread over a surface of the bounding box's size and grow
    // the cells until most sampled points find a neighbour.
    let mut cell = diag / (points.len() as f64).sqrt();
    let stride = points.len().div_ceil(20_000).max(1);
    let mut grid = Grid::default();
    let mut d: Vec<f64> = Vec::new();
    let sampled = pos.len().div_ceil(stride);
    for _ in 0..60 {
        grid.build(&pos, None, cell);
        d.clear();
        for i in (0..pos.len()).step_by(stride) {
            let p = pos[i];
            let mut best = f64::INFINITY;
            grid.for_each_near(&p, |slot| {
                let q = grid.pos[slot];
                let r2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                if r2 > 0.0 && r2 < best {
                    best = r2;
                }
            });
            if best <= cell * cell {
                d.push(best.sqrt());
            }
        }
        if 2 * d.len() > sampled || cell > diag {
            break;
        }
        cell *= 2.0;
    }
    // Points without a neighbour within `cell` have a larger distance than every found one, so
    // the median of all sampled points is the (sampled/2)-th found distance.
    d.sort_by(f64::total_cmp);
    d.get(sampled / 2).copied()
}
