//! PNG charts of run results (plotters, bitmap backend, bundled DejaVu Sans so
//! no system fonts are needed): time series on two y axes (the paper's Fig. 5:
//! capillary depth and absorbed power against time) and mean ± standard
//! deviation per variant (Figs. 7 and 10).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

/// DejaVu Sans (Bitstream Vera licence, redistributable), compiled in.
const FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled font as "sans-serif" (once per process).
pub fn ensure_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled font is valid; a failure here would only mean text is missing.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// An error while drawing a chart (names the file).
#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot draw chart: {message}")]
pub struct ChartError {
    /// Output file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

fn err(path: &Path, e: impl std::fmt::Display) -> ChartError {
    ChartError { path: path.display().to_string(), message: e.to_string() }
}

fn range(values: &[f64]) -> (f64, f64) {
    let (lo, hi) = values.iter().filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-300 {
        let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// One curve: label, values, and the factor that converts SI to the plotted unit.
#[derive(Clone, Copy, Debug)]
pub struct Series<'a> {
    /// Axis/legend label, with the plotted unit (e.g. "capillary depth (mm)").
    pub label: &'a str,
    /// Values in SI.
    pub values: &'a [f64],
    /// Plotted value = SI value × scale (e.g. 1e3 for m → mm).
    pub scale: f64,
}

/// Two curves against time on a left and a right axis (e.g. depth and absorbed
/// power, the paper's Fig. 5). `time_s` in s, plotted in ms.
pub fn plot_two_axes(path: &Path, title: &str, time_s: &[f64], left: Series, right: Series) -> Result<(), ChartError> {
    ensure_font();
    if time_s.len() != left.values.len() || time_s.len() != right.values.len() {
        return Err(err(path, "series lengths differ from the time axis"));
    }
    let t_ms: Vec<f64> = time_s.iter().map(|t| t * 1e3).collect();
    let l: Vec<f64> = left.values.iter().map(|v| v * left.scale).collect();
    let r: Vec<f64> = right.values.iter().map(|v| v * right.scale).collect();
    let (t0, t1) = range(&t_ms);
    let (l0, l1) = range(&l);
    let (r0, r1) = range(&r);
    {
        let root = BitMapBackend::new(path, (1000, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .right_y_label_area_size(70)
            .build_cartesian_2d(t0..t1, l0..l1)
            .map_err(|e| err(path, e))?
            .set_secondary_coord(t0..t1, r0..r1);
        chart.configure_mesh().x_desc("time (ms)").y_desc(left.label).label_style(("sans-serif", 15)).draw().map_err(|e| err(path, e))?;
        chart.configure_secondary_axes().y_desc(right.label).label_style(("sans-serif", 15)).draw().map_err(|e| err(path, e))?;
        chart
            .draw_series(LineSeries::new(t_ms.iter().copied().zip(l.iter().copied()), BLUE.stroke_width(2)))
            .map_err(|e| err(path, e))?
            .label(left.label)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        chart
            .draw_secondary_series(LineSeries::new(t_ms.iter().copied().zip(r.iter().copied()), RED.stroke_width(2)))
            .map_err(|e| err(path, e))?
            .label(right.label)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    Ok(())
}

/// Mean ± standard deviation per labelled variant, as points with error bars
/// (the paper's Figs. 7 and 10). Values in SI, multiplied by `scale` for the plot.
pub fn plot_error_bars(
    path: &Path,
    title: &str,
    y_label: &str,
    labels: &[String],
    mean: &[f64],
    std: &[f64],
    scale: f64,
) -> Result<(), ChartError> {
    ensure_font();
    if labels.len() != mean.len() || labels.len() != std.len() || labels.is_empty() {
        return Err(err(path, "need one mean and one standard deviation per label"));
    }
    let lo: Vec<f64> = mean.iter().zip(std).map(|(m, s)| (m - s) * scale).collect();
    let hi: Vec<f64> = mean.iter().zip(std).map(|(m, s)| (m + s) * scale).collect();
    let (y0, y1) = range(&[lo.as_slice(), hi.as_slice()].concat());
    let n = labels.len();
    {
        let root = BitMapBackend::new(path, (900, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5..(n as f64 - 0.5), y0..y1)
            .map_err(|e| err(path, e))?;
        let labels_owned: Vec<String> = labels.to_vec();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            .x_label_formatter(&|x: &f64| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels_owned.len() {
                    labels_owned[i as usize].clone()
                } else {
                    String::new()
                }
            })
            .y_desc(y_label)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| err(path, e))?;
        chart
            .draw_series((0..n).map(|i| ErrorBar::new_vertical(i as f64, lo[i], mean[i] * scale, hi[i], BLUE.filled().stroke_width(2), 12)))
            .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png_size(path: &Path) -> (u32, u32) {
        let b = std::fs::read(path).unwrap();
        assert_eq!(&b[1..4], b"PNG");
        (u32::from_be_bytes(b[16..20].try_into().unwrap()), u32::from_be_bytes(b[20..24].try_into().unwrap()))
    }

    #[test]
    fn charts_are_written_as_png() {
        let dir = std::env::temp_dir().join(format!("keyhole-charts-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 1e-4).collect();
        let d: Vec<f64> = t.iter().map(|t| 1e-3 * (1.0 + (t * 3e3).sin() * 0.1)).collect();
        let p: Vec<f64> = t.iter().map(|t| 600.0 + 50.0 * (t * 3e3).sin()).collect();
        let f = dir.join("fig5.png");
        plot_two_axes(
            &f,
            "depth and power",
            &t,
            Series { label: "capillary depth (mm)", values: &d, scale: 1e3 },
            Series { label: "absorbed power (W)", values: &p, scale: 1.0 },
        )
        .unwrap();
        assert_eq!(png_size(&f), (1000, 560));
        let g = dir.join("fig7.png");
        plot_error_bars(
            &g,
            "depth",
            "depth (mm)",
            &["N".into(), "S 0.5".into(), "V 3.5/0".into()],
            &[1e-3, 1.1e-3, 0.9e-3],
            &[1e-4, 2e-4, 0.5e-4],
            1e3,
        )
        .unwrap();
        assert_eq!(png_size(&g), (900, 560));
        assert!(plot_error_bars(&g, "x", "y", &["a".into()], &[1.0, 2.0], &[0.1], 1.0).is_err());
    }
}
