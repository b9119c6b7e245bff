//! Exact enthalpy method for piecewise-linear c_p with a latent heat of fusion
//! released linearly in T over [T_s, T_l].
//!
//! On every interval [T_i, T_{i+1}] between the c_p breakpoints, T_s and T_l,
//! dh/dT = c_p(T) + L_f/(T_l − T_s)·[T_s ≤ T < T_l] is linear in T, so
//! h(T) = h_i + a_i (T − T_i) + ½ b_i (T − T_i)² and the inverse is the root
//! T − T_i = 2Δh / (a_i + √(a_i² + 2 b_i Δh)), which is exact and stable.
//! Outside the breakpoints c_p is constant, so h is linear there.

use crate::curve::Curve;

/// Precomputed h(T) / T(h) for one material. Evaluation is a binary search plus
/// a closed form: no iteration, no allocation.
///
/// ```
/// use materials::{Curve, EnthalpyTable};
/// let e = EnthalpyTable::new(&Curve::Constant(1000.0), 900.0, 950.0, 4.0e5, 298.15);
/// let h = e.enthalpy(1500.0);
/// assert!((e.temperature(h) - 1500.0).abs() < 1e-9);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct EnthalpyTable {
    t: Vec<f64>,
    h: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    /// c_p below the first breakpoint (no latent ramp there).
    a_below: f64,
}

impl EnthalpyTable {
    /// Builds the table for `cp` with latent heat `latent_j_kg` over
    /// [`solidus_k`, `liquidus_k`] (`solidus_k < liquidus_k`), zero at `zero_k`.
    pub fn new(cp: &Curve, solidus_k: f64, liquidus_k: f64, latent_j_kg: f64, zero_k: f64) -> Self {
        let mut t: Vec<f64> = cp.breakpoints();
        t.push(solidus_k);
        t.push(liquidus_k);
        t.sort_by(f64::total_cmp);
        t.dedup();
        let ramp = latent_j_kg / (liquidus_k - solidus_k);
        let mut h = Vec::with_capacity(t.len());
        let mut a = Vec::with_capacity(t.len());
        let mut b = Vec::with_capacity(t.len());
        let mut acc = 0.0;
        for i in 0..t.len() {
            let mushy = t[i] >= solidus_k && t[i] < liquidus_k;
            let ai = cp.eval(t[i]) + if mushy { ramp } else { 0.0 };
            let bi = if i + 1 < t.len() { cp.slope(t[i]) } else { 0.0 };
            // c_p can jump at a breakpoint only through the table's own rows, which
            // are linear in between, so a_i + b_i (T - T_i) is exact up to T_{i+1}.
            h.push(acc);
            a.push(ai);
            b.push(bi);
            if i + 1 < t.len() {
                let dt = t[i + 1] - t[i];
                acc += ai * dt + 0.5 * bi * dt * dt;
            }
        }
        let a_below = cp.eval(t[0]);
        let mut table = EnthalpyTable { t, h, a, b, a_below };
        let offset = table.enthalpy(zero_k);
        table.h.iter_mut().for_each(|v| *v -= offset);
        table
    }

    /// Specific enthalpy h(T) in J/kg.
    #[inline]
    pub fn enthalpy(&self, t_k: f64) -> f64 {
        let t0 = self.t[0];
        if t_k <= t0 {
            return self.h[0] + self.a_below * (t_k - t0);
        }
        let i = self.t.partition_point(|&x| x <= t_k) - 1;
        let dt = t_k - self.t[i];
        self.h[i] + self.a[i] * dt + 0.5 * self.b[i] * dt * dt
    }

    /// Temperature T(h) in K.
    #[inline]
    pub fn temperature(&self, h_j_kg: f64) -> f64 {
        if h_j_kg <= self.h[0] {
            return self.t[0] + (h_j_kg - self.h[0]) / self.a_below;
        }
        let i = self.h.partition_point(|&x| x <= h_j_kg) - 1;
        let dh = h_j_kg - self.h[i];
        let (a, b) = (self.a[i], self.b[i]);
        self.t[i] + 2.0 * dh / (a + (a * a + 2.0 * b * dh).max(0.0).sqrt())
    }
}
