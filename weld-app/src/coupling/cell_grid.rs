//! A uniform cell grid over points, sorted by cell with a counting sort (no hash
//! map), reusable between calls without reallocating once warm.

use nalgebra::Point3;

/// Points binned in cubic cells of side `cell_m`.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    origin: [f64; 3],
    cell_m: f64,
    dims: [usize; 3],
    /// `start[c]..start[c + 1]` indexes `order` for cell `c`.
    start: Vec<u32>,
    /// Point indices sorted by cell.
    order: Vec<u32>,
    cell_of: Vec<u32>,
}

impl CellGrid {
    /// An empty grid (call [`CellGrid::build`]).
    pub fn new() -> Self {
        Self::default()
    }

    /// Bins `points` (all finite) into cells of side `cell_m` (> 0).
    pub fn build(&mut self, points: &[Point3<f64>], cell_m: f64) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if points.is_empty() {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        self.origin = lo;
        self.cell_m = cell_m;
        for k in 0..3 {
            self.dims[k] = (((hi[k] - lo[k]) / cell_m).floor() as usize + 1).max(1);
        }
        let n_cells = self.dims[0] * self.dims[1] * self.dims[2];
        self.start.clear();
        self.start.resize(n_cells + 1, 0);
        self.cell_of.clear();
        for p in points {
            let c = self.cell_index(self.cell_coords(p));
            self.cell_of.push(c as u32);
            self.start[c + 1] += 1;
        }
        for c in 0..n_cells {
            self.start[c + 1] += self.start[c];
        }
        self.order.clear();
        self.order.resize(points.len(), 0);
        // stable counting sort: cursor per cell (reuse `start` shifted)
        let mut cursor: Vec<u32> = self.start[..n_cells].to_vec();
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.order[cursor[c as usize] as usize] = i as u32;
            cursor[c as usize] += 1;
        }
    }

    fn cell_coords(&self, p: &Point3<f64>) -> [usize; 3] {
        let mut c = [0usize; 3];
        for k in 0..3 {
            let f = ((p[k] - self.origin[k]) / self.cell_m).floor();
            c[k] = (f.max(0.0) as usize).min(self.dims[k] - 1);
        }
        c
    }

    fn cell_index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Calls `f(j)` for every point j in the cells overlapping the ball of radius
    /// `radius_m` (≤ cell size × k) around `q`, in a deterministic order. The
    /// caller checks the exact distance.
    pub fn for_each_candidate(&self, q: &Point3<f64>, radius_m: f64, mut f: impl FnMut(usize)) {
        if self.order.is_empty() {
            return;
        }
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for k in 0..3 {
            let a = ((q[k] - radius_m - self.origin[k]) / self.cell_m).floor();
            let b = ((q[k] + radius_m - self.origin[k]) / self.cell_m).floor();
            if b < 0.0 || a > (self.dims[k] - 1) as f64 {
                return;
            }
            lo[k] = a.max(0.0) as usize;
            hi[k] = (b as usize).min(self.dims[k] - 1);
        }
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let row = self.cell_index([lo[0], y, z]);
                let (s, e) = (self.start[row] as usize, self.start[row + hi[0] - lo[0] + 1] as usize);
                for &j in &self.order[s..e] {
                    f(j as usize);
                }
            }
        }
    }
}
