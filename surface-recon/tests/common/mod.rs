//! Test clouds with analytic surfaces: Fibonacci sphere, flat square lattice, and a plate with
//! a paraboloid cavity sampled on a simple-cubic particle lattice.
#![allow(dead_code)]

use surface_recon::nalgebra::{Point3, Vector3};

/// `n` points of the Fibonacci (golden-angle) spiral on a sphere of radius `r` about `c`, with outward normals.
pub fn fibonacci_sphere(n: usize, r: f64, c: Point3<f64>) -> (Vec<Point3<f64>>, Vec<Vector3<f64>>) {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut pts = Vec::with_capacity(n);
    let mut nrm = Vec::with_capacity(n);
    for k in 0..n {
        let z = 1.0 - (2 * k + 1) as f64 / n as f64;
        let s = (1.0 - z * z).sqrt();
        let phi = golden * k as f64;
        let v = Vector3::new(s * phi.cos(), s * phi.sin(), z);
        pts.push(c + v * r);
        nrm.push(v);
    }
    (pts, nrm)
}

/// Nearest-neighbour spacing of a Fibonacci sphere (hexagonal-like, area per point 4πr²/n).
pub fn fibonacci_spacing(n: usize, r: f64) -> f64 {
    (4.0 * std::f64::consts::PI / n as f64 * 2.0 / 3f64.sqrt()).sqrt() * r
}

/// An `nx × ny` square lattice of spacing `dx` in the plane z = 0, offset by `origin`, normals +z.
pub fn flat_lattice(nx: usize, ny: usize, dx: f64, origin: Vector3<f64>) -> (Vec<Point3<f64>>, Vec<Vector3<f64>>) {
    let mut pts = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            pts.push(Point3::new(i as f64 * dx, j as f64 * dx, 0.0) + origin);
        }
    }
    let n = pts.len();
    (pts, vec![Vector3::z(); n])
}

/// A plate `[0, nx dx] × [0, ny dx] × [0, nz dx]` filled with particles at `(i + ½, j + ½, k + ½) dx`,
/// minus a paraboloid cavity about the plate's vertical centre line: vapour where
/// `z > top − depth (1 − ρ²/R²)`, `ρ < R`.
#[derive(Debug, Clone, Copy)]
pub struct CavityPlate {
    /// Cells in x, y, z.
    pub n: [usize; 3],
    /// Lattice spacing.
    pub dx: f64,
    /// Cavity radius at the top surface.
    pub radius: f64,
    /// Cavity depth.
    pub depth: f64,
    /// If true the plate continues beyond its sides and bottom (only the top and the cavity are
    /// surface); otherwise the whole closed plate surface is.
    pub open: bool,
}

impl CavityPlate {
    /// Top surface height.
    pub fn top(&self) -> f64 {
        self.n[2] as f64 * self.dx
    }
    fn axis(&self) -> (f64, f64) {
        (0.5 * self.n[0] as f64 * self.dx, 0.5 * self.n[1] as f64 * self.dx)
    }
    /// Whether the point is metal (inside the plate, outside the cavity).
    pub fn is_metal(&self, p: &Point3<f64>) -> bool {
        let (ax, ay) = self.axis();
        let r2 = (p.x - ax).powi(2) + (p.y - ay).powi(2);
        let in_cavity = r2 < self.radius * self.radius && p.z > self.top() - self.depth * (1.0 - r2 / (self.radius * self.radius));
        !in_cavity && p.z < self.top()
    }
    fn site(&self, i: i64, j: i64, k: i64) -> Point3<f64> {
        Point3::new((i as f64 + 0.5) * self.dx, (j as f64 + 0.5) * self.dx, (k as f64 + 0.5) * self.dx)
    }
    fn solid(&self, i: i64, j: i64, k: i64) -> bool {
        let inside = (0..self.n[0] as i64).contains(&i) && (0..self.n[1] as i64).contains(&j) && (0..self.n[2] as i64).contains(&k);
        if !inside {
            // Open plate: metal continues beyond the sides and below.
            return self.open && k < self.n[2] as i64 && self.is_metal(&self.site(i, j, k));
        }
        self.is_metal(&self.site(i, j, k))
    }
    /// All metal particles, and for each whether it has an empty 6-neighbour (the analytic outer layer).
    pub fn particles(&self) -> (Vec<Point3<f64>>, Vec<bool>) {
        let mut pts = Vec::new();
        let mut surf = Vec::new();
        for k in 0..self.n[2] as i64 {
            for j in 0..self.n[1] as i64 {
                for i in 0..self.n[0] as i64 {
                    if !self.solid(i, j, k) {
                        continue;
                    }
                    pts.push(self.site(i, j, k));
                    let s = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
                        .iter()
                        .any(|&(a, b, c)| !self.solid(i + a, j + b, k + c));
                    surf.push(s);
                }
            }
        }
        (pts, surf)
    }
    /// The surface particles (empty 6-neighbour) with normals from a box-kernel colour gradient
    /// (sum of the directions to the empty sites of the 5 × 5 × 5 neighbourhood, weighted 1/r²).
    pub fn surface(&self) -> (Vec<Point3<f64>>, Vec<Vector3<f64>>) {
        let mut pts = Vec::new();
        let mut nrm = Vec::new();
        for k in 0..self.n[2] as i64 {
            for j in 0..self.n[1] as i64 {
                for i in 0..self.n[0] as i64 {
                    if !self.solid(i, j, k) {
                        continue;
                    }
                    let six = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)];
                    if !six.iter().any(|&(a, b, c)| !self.solid(i + a, j + b, k + c)) {
                        continue;
                    }
                    let mut g = Vector3::zeros();
                    for c in -2i64..=2 {
                        for b in -2i64..=2 {
                            for a in -2i64..=2 {
                                let d2 = (a * a + b * b + c * c) as f64;
                                if d2 > 0.0 && d2 <= 4.0 && !self.solid(i + a, j + b, k + c) {
                                    g += Vector3::new(a as f64, b as f64, c as f64) / d2;
                                }
                            }
                        }
                    }
                    pts.push(self.site(i, j, k));
                    nrm.push(g.normalize());
                }
            }
        }
        (pts, nrm)
    }
    /// Analytic outward normal of the smooth surface nearest to `p` (cavity wall or top plane;
    /// for the closed plate also the sides and bottom).
    pub fn analytic_normal(&self, p: &Point3<f64>) -> Vector3<f64> {
        let (ax, ay) = self.axis();
        let (x, y) = (p.x - ax, p.y - ay);
        let r2 = x * x + y * y;
        let r = self.radius;
        // Paraboloid z = top − depth + depth ρ²/R²; outward (into the cavity) normal ∝ (−∂z/∂x, −∂z/∂y, 1).
        let grad = 2.0 * self.depth / (r * r);
        let wall = Vector3::new(-grad * x, -grad * y, 1.0).normalize();
        let below_wall = self.top() - self.depth * (1.0 - r2 / (r * r)) - p.z;
        let to_top = self.top() - p.z;
        if !self.open {
            let d = [p.x, self.n[0] as f64 * self.dx - p.x, p.y, self.n[1] as f64 * self.dx - p.y, p.z];
            let m = d.iter().cloned().fold(f64::INFINITY, f64::min);
            let dist_cav = if r2 < r * r { below_wall.abs() / (1.0 + grad * grad * r2).sqrt() } else { f64::INFINITY };
            if m < to_top.min(dist_cav) {
                let k = d.iter().position(|&v| v == m).unwrap_or(0);
                return [-Vector3::x(), Vector3::x(), -Vector3::y(), Vector3::y(), -Vector3::z()][k];
            }
        }
        if r2 < r * r && below_wall / (1.0 + grad * grad * r2).sqrt() < to_top { wall } else { Vector3::z() }
    }
    /// Analytic area of the open surface: top plane minus the cavity opening plus the paraboloid wall.
    pub fn open_area(&self) -> f64 {
        let (lx, ly) = (self.n[0] as f64 * self.dx, self.n[1] as f64 * self.dx);
        let (r, d) = (self.radius, self.depth);
        // Paraboloid z = d ρ²/R²: lateral area = π R / (6 d²) ((R² + 4d²)^{3/2} − R³)... in terms of a = d/R²:
        let a = d / (r * r);
        let wall = std::f64::consts::PI / (6.0 * a * a) * ((1.0 + 4.0 * a * a * r * r).powf(1.5) - 1.0);
        lx * ly - std::f64::consts::PI * r * r + wall
    }

    /// Closest point of the smooth open surface (top plane or paraboloid wall) to `p`, and its
    /// outward normal there.
    pub fn project(&self, p: &Point3<f64>) -> (Point3<f64>, Vector3<f64>) {
        let (ax, ay) = self.axis();
        let (x, y) = (p.x - ax, p.y - ay);
        let rp = (x * x + y * y).sqrt();
        let a = self.depth / (self.radius * self.radius);
        let z0 = self.top() - self.depth;
        // Minimise (r − rp)² + (z0 + a r² − zp)² over r ∈ [0, R] by Newton's method.
        let mut r = rp.min(self.radius);
        for _ in 0..50 {
            let f = z0 + a * r * r - p.z;
            let g = (r - rp) + f * 2.0 * a * r;
            let h = 1.0 + 2.0 * a * f + 4.0 * a * a * r * r;
            let step = g / h.max(1e-12);
            r = (r - step).clamp(0.0, self.radius);
            if step.abs() < 1e-15 * self.radius {
                break;
            }
        }
        let (ux, uy) = if rp > 0.0 { (x / rp, y / rp) } else { (1.0, 0.0) };
        let on_wall = Point3::new(ax + r * ux, ay + r * uy, z0 + a * r * r);
        let on_top = Point3::new(p.x, p.y, self.top());
        let top_ok = rp >= self.radius;
        if top_ok && (on_top - p).norm() <= (on_wall - p).norm() {
            (on_top, Vector3::z())
        } else {
            let n = Vector3::new(-2.0 * a * r * ux, -2.0 * a * r * uy, 1.0).normalize();
            (on_wall, n)
        }
    }
    /// Analytic area of the open surface over the part of the top plane the particles span
    /// (`[dx/2, L − dx/2]` in x and y).
    pub fn open_area_inner(&self) -> f64 {
        let shrink = ((self.n[0] - 1) * (self.n[1] - 1)) as f64 * self.dx * self.dx - (self.n[0] * self.n[1]) as f64 * self.dx * self.dx;
        self.open_area() + shrink
    }
}
