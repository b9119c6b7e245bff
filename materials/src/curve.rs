//! Temperature-dependent scalar properties: a constant or a piecewise-linear table.

use serde::{Deserialize, Serialize};

/// A property as a function of temperature: a constant, or a piecewise-linear
/// table of `(T in K, value)` rows with strictly increasing T, held constant
/// beyond its first and last row.
///
/// In TOML: `density_kg_m3 = 2700.0` or
/// `density_kg_m3 = { table = [[293.0, 2700.0], [933.0, 2550.0]] }`.
///
/// ```
/// use materials::Curve;
/// let c = Curve::table(vec![[300.0, 1.0], [400.0, 3.0]]);
/// assert_eq!(c.eval(350.0), 2.0);
/// assert_eq!(c.eval(1000.0), 3.0); // held beyond the last row
/// assert_eq!(c.slope(350.0), 0.02);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Curve {
    /// The same value at every temperature.
    Constant(f64),
    /// Piecewise-linear in T.
    Table {
        /// Rows `[T_K, value]`, strictly increasing in T.
        table: Vec<[f64; 2]>,
    },
}

impl Curve {
    /// A table from rows `[T_K, value]` (not validated; see [`Curve::check`]).
    pub fn table(rows: Vec<[f64; 2]>) -> Self {
        Curve::Table { table: rows }
    }

    /// Samples `f` at the temperatures `ts` into a table (used for built-in
    /// formulas such as Arrhenius viscosities).
    pub fn sampled(ts: &[f64], f: impl Fn(f64) -> f64) -> Self {
        Curve::Table { table: ts.iter().map(|&t| [t, f(t)]).collect() }
    }

    /// Value at `t_k`.
    #[inline]
    pub fn eval(&self, t_k: f64) -> f64 {
        match self {
            Curve::Constant(v) => *v,
            Curve::Table { table } => {
                let n = table.len();
                if n == 0 {
                    return f64::NAN;
                }
                if t_k <= table[0][0] {
                    return table[0][1];
                }
                if t_k >= table[n - 1][0] {
                    return table[n - 1][1];
                }
                let i = table.partition_point(|r| r[0] <= t_k) - 1;
                let [t0, v0] = table[i];
                let [t1, v1] = table[i + 1];
                v0 + (v1 - v0) * (t_k - t0) / (t1 - t0)
            }
        }
    }

    /// dvalue/dT at `t_k` (zero outside the table and for constants; at a row the
    /// slope of the segment to its right).
    #[inline]
    pub fn slope(&self, t_k: f64) -> f64 {
        match self {
            Curve::Constant(_) => 0.0,
            Curve::Table { table } => {
                let n = table.len();
                if n < 2 || t_k < table[0][0] || t_k >= table[n - 1][0] {
                    return 0.0;
                }
                let i = table.partition_point(|r| r[0] <= t_k) - 1;
                let [t0, v0] = table[i];
                let [t1, v1] = table[i + 1];
                (v1 - v0) / (t1 - t0)
            }
        }
    }

    /// Breakpoint temperatures (empty for a constant).
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            Curve::Constant(_) => Vec::new(),
            Curve::Table { table } => table.iter().map(|r| r[0]).collect(),
        }
    }

    /// Checks finiteness, ordering and (optionally) positivity; `Err` carries
    /// the problem for [`crate::MaterialError`].
    pub(crate) fn check(&self, positive: bool) -> Result<(), CurveProblem> {
        let check_value = |v: f64, at: Option<f64>| -> Result<(), CurveProblem> {
            if !v.is_finite() {
                return Err(CurveProblem::NotFinite { at_k: at });
            }
            if positive && v <= 0.0 {
                return Err(CurveProblem::NonPositive { value: v, at_k: at });
            }
            if !positive && v < 0.0 {
                return Err(CurveProblem::NonPositive { value: v, at_k: at });
            }
            Ok(())
        };
        match self {
            Curve::Constant(v) => check_value(*v, None),
            Curve::Table { table } => {
                if table.is_empty() {
                    return Err(CurveProblem::Empty);
                }
                for (i, r) in table.iter().enumerate() {
                    if !r[0].is_finite() || r[0] <= 0.0 {
                        return Err(CurveProblem::BadTemperature { row: i, t_k: r[0] });
                    }
                    check_value(r[1], Some(r[0]))?;
                    if i > 0 && r[0] <= table[i - 1][0] {
                        return Err(CurveProblem::Unsorted { row: i, previous_k: table[i - 1][0], t_k: r[0] });
                    }
                }
                Ok(())
            }
        }
    }
}

/// What is wrong with a [`Curve`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum CurveProblem {
    NotFinite { at_k: Option<f64> },
    NonPositive { value: f64, at_k: Option<f64> },
    Empty,
    BadTemperature { row: usize, t_k: f64 },
    Unsorted { row: usize, previous_k: f64, t_k: f64 },
}
