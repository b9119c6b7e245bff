//! A tabulated phase function: p(μ) piecewise linear in μ = cos θ between
//! the rows of a table, normalised to 2π ∫ p dμ = 1, sampled by inverting
//! its exact (piecewise quadratic) CDF. This is how a user brings a Mie phase
//! function computed elsewhere (Mitsuba 3's `tabphase` uses the same scheme
//! on a regular μ grid).
//!
//! File format ([`TabulatedPhase::read_file`]): text, one `θ p(θ)` row per
//! line, θ in degrees from 0 to 180 (strictly increasing), p(θ) ≥ 0 in any
//! unit (it is renormalised); columns separated by whitespace or a comma;
//! `#` starts a comment; a non-numeric first line is taken as a header.

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

use rand::Rng;

use super::PhaseFunction;
use crate::rng::uniform01;

/// Why a phase-function table was rejected.
#[derive(Debug, thiserror::Error)]
pub enum PhaseTableError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A row could not be parsed.
    #[error("{origin}: line {line}: {message}")]
    Parse {
        /// The file (or `<table>`).
        origin: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The table as a whole is unusable.
    #[error("{origin}: {message}")]
    Invalid {
        /// The file (or `<table>`).
        origin: String,
        /// What is wrong.
        message: String,
    },
}

/// A phase function from a table (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct TabulatedPhase {
    /// Nodes μ_j, strictly increasing from −1 to 1.
    mu: Vec<f64>,
    /// Normalised p(μ_j) per steradian.
    p: Vec<f64>,
    /// CDF at the nodes (of 2π p dμ), cdf[0] = 0, last = 1.
    cdf: Vec<f64>,
    g: f64,
}

impl TabulatedPhase {
    /// Builds the table from (θ in rad, p(θ)) rows; θ must run strictly
    /// increasing from 0 to π (to 1e-9 rad) and p must be finite and ≥ 0 with
    /// a positive integral.
    ///
    /// ```
    /// use optics::phase::{PhaseFunction, TabulatedPhase};
    /// let t = TabulatedPhase::from_theta_rows(&[(0.0, 1.0), (std::f64::consts::PI, 1.0)]).unwrap();
    /// assert!((t.pdf(0.2) - 1.0 / (4.0 * std::f64::consts::PI)).abs() < 1e-12);
    /// assert!(t.mean_cosine().abs() < 1e-12);
    /// ```
    pub fn from_theta_rows(rows: &[(f64, f64)]) -> Result<Self, PhaseTableError> {
        Self::build(rows, "<table>")
    }

    /// Builds the table from (μ = cos θ, p(μ)) rows, μ strictly increasing from −1 to 1.
    pub fn from_cos_rows(rows: &[(f64, f64)]) -> Result<Self, PhaseTableError> {
        let origin = "<table>";
        let bad = |message: String| PhaseTableError::Invalid { origin: origin.into(), message };
        if rows.len() < 2 {
            return Err(bad(format!("needs at least 2 rows, got {}", rows.len())));
        }
        for (i, &(mu, p)) in rows.iter().enumerate() {
            if !mu.is_finite() || !p.is_finite() || p < 0.0 {
                return Err(bad(format!("row {i}: μ = {mu}, p = {p}: need finite μ and finite p ≥ 0")));
            }
            if i > 0 && mu <= rows[i - 1].0 {
                return Err(bad(format!("row {i}: μ = {mu} not strictly increasing")));
            }
        }
        if (rows[0].0 + 1.0).abs() > 1e-9 || (rows[rows.len() - 1].0 - 1.0).abs() > 1e-9 {
            return Err(bad("μ must run from −1 to 1 (θ from 180° to 0°)".into()));
        }
        let mut mu: Vec<f64> = rows.iter().map(|r| r.0).collect();
        mu[0] = -1.0;
        let last = mu.len() - 1;
        mu[last] = 1.0;
        let mut p: Vec<f64> = rows.iter().map(|r| r.1).collect();
        let mut cdf = vec![0.0; mu.len()];
        for j in 1..mu.len() {
            cdf[j] = cdf[j - 1] + 0.5 * (p[j] + p[j - 1]) * (mu[j] - mu[j - 1]);
        }
        let total = cdf[last];
        if total <= 0.0 || !total.is_finite() {
            return Err(bad("the phase function integrates to zero".into()));
        }
        let scale = 1.0 / (TAU * total);
        p.iter_mut().for_each(|v| *v *= scale);
        cdf.iter_mut().for_each(|v| *v /= total);
        cdf[last] = 1.0;
        // g = 2π Σ ∫ μ (p0 + a (μ − μ0)) dμ, exact for the linear pieces.
        let mut g = 0.0;
        for j in 1..mu.len() {
            let (m0, m1, p0, p1) = (mu[j - 1], mu[j], p[j - 1], p[j]);
            let h = m1 - m0;
            // ∫ μ p dμ over a linear piece = h (p0 (2 m0 + m1) + p1 (m0 + 2 m1)) / 6
            g += h * (p0 * (2.0 * m0 + m1) + p1 * (m0 + 2.0 * m1)) / 6.0;
        }
        Ok(Self { mu, p, cdf, g: TAU * g })
    }

    fn build(rows: &[(f64, f64)], origin: &str) -> Result<Self, PhaseTableError> {
        let bad = |message: String| PhaseTableError::Invalid { origin: origin.into(), message };
        if rows.len() < 2 {
            return Err(bad(format!("needs at least 2 rows, got {}", rows.len())));
        }
        for (i, &(t, p)) in rows.iter().enumerate() {
            if !t.is_finite() || !p.is_finite() || p < 0.0 {
                return Err(bad(format!("row {}: θ = {t}, p = {p}: need finite θ and finite p ≥ 0", i + 1)));
            }
            if i > 0 && t <= rows[i - 1].0 {
                return Err(bad(format!("row {}: θ = {t} rad is not larger than the previous row", i + 1)));
            }
        }
        let pi = std::f64::consts::PI;
        if rows[0].0.abs() > 1e-9 || (rows[rows.len() - 1].0 - pi).abs() > 1e-9 {
            return Err(bad(format!(
                "θ must run from 0° to 180°, got {:.6}° to {:.6}°",
                rows[0].0.to_degrees(),
                rows[rows.len() - 1].0.to_degrees()
            )));
        }
        let cos_rows: Vec<(f64, f64)> = rows.iter().rev().map(|&(t, p)| (t.cos(), p)).collect();
        // cos is strictly decreasing on [0, π], so the reversed rows increase,
        // except where neighbouring θ are closer than cos can resolve.
        for w in cos_rows.windows(2) {
            if w[1].0 <= w[0].0 {
                return Err(bad("two θ rows are too close to be told apart in cos θ".into()));
            }
        }
        Self::from_cos_rows(&cos_rows).map_err(|e| match e {
            PhaseTableError::Invalid { message, .. } => PhaseTableError::Invalid { origin: origin.into(), message },
            other => other,
        })
    }

    /// Reads a table file (format in the module docs).
    pub fn read_file(path: impl AsRef<Path>) -> Result<Self, PhaseTableError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| PhaseTableError::Io { path: path.to_path_buf(), source })?;
        let origin = path.display().to_string();
        let rows = parse_rows(&text, &origin)?;
        Self::build(&rows, &origin)
    }

    /// Parses table text (format in the module docs); `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, PhaseTableError> {
        let rows = parse_rows(text, origin)?;
        Self::build(&rows, origin)
    }

    /// The table nodes μ_j and the normalised p(μ_j).
    pub fn nodes(&self) -> (&[f64], &[f64]) {
        (&self.mu, &self.p)
    }
}

fn parse_rows(text: &str, origin: &str) -> Result<Vec<(f64, f64)>, PhaseTableError> {
    let mut rows = Vec::new();
    let mut first_data_line = true;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(|c: char| c == ',' || c.is_whitespace()).filter(|s| !s.is_empty()).collect();
        let parsed: Option<Vec<f64>> = cols.iter().map(|c| c.parse::<f64>().ok()).collect();
        match parsed {
            Some(v) if v.len() >= 2 => rows.push((v[0].to_radians(), v[1])),
            None if first_data_line => {} // header
            _ => {
                return Err(PhaseTableError::Parse {
                    origin: origin.into(),
                    line: i + 1,
                    message: format!("expected two numbers `theta_deg p`, got `{line}`"),
                });
            }
        }
        first_data_line = false;
    }
    Ok(rows)
}

impl PhaseFunction for TabulatedPhase {
    fn pdf(&self, cos_theta: f64) -> f64 {
        let mu = cos_theta.clamp(-1.0, 1.0);
        let j = self.mu.partition_point(|&m| m <= mu).clamp(1, self.mu.len() - 1);
        let (m0, m1) = (self.mu[j - 1], self.mu[j]);
        let t = (mu - m0) / (m1 - m0);
        self.p[j - 1] + t * (self.p[j] - self.p[j - 1])
    }
    fn sample_cos_theta(&self, rng: &mut dyn Rng) -> f64 {
        let u = uniform01(rng);
        let j = self.cdf.partition_point(|&c| c <= u).clamp(1, self.cdf.len() - 1);
        let (m0, m1) = (self.mu[j - 1], self.mu[j]);
        // Within the piece, density 2π (p0 + a x) for x = μ − μ0.
        let p0 = TAU * self.p[j - 1];
        let p1 = TAU * self.p[j];
        let h = m1 - m0;
        let a = (p1 - p0) / h;
        let r = u - self.cdf[j - 1];
        let disc = (p0 * p0 + 2.0 * a * r).max(0.0);
        let denom = p0 + disc.sqrt();
        let x = if denom > 0.0 { 2.0 * r / denom } else { 0.0 };
        (m0 + x.clamp(0.0, h)).clamp(-1.0, 1.0)
    }
    fn mean_cosine(&self) -> f64 {
        self.g
    }
}
