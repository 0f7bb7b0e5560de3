//! Line charts of learning curves, written as SVG and PNG.
//!
//! PNG text is drawn from the DejaVu Sans font embedded in the binary (the `dejavu` crate), so plots
//! render the same on a machine without any font installed.

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// One curve.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    /// (x, y) points in x order.
    pub points: Vec<(f64, f64)>,
}

/// A horizontal reference line (e.g. the optimum).
#[derive(Clone, Debug)]
pub struct RefLine {
    pub name: String,
    pub y: f64,
}

/// A shaded range around series `series` (its index in [`Chart::series`]): (x, low, high) points in
/// x order, e.g. a confidence interval.
#[derive(Clone, Debug)]
pub struct Band {
    pub series: usize,
    pub points: Vec<(f64, f64, f64)>,
}

/// What to draw.
#[derive(Clone, Debug)]
pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Series],
    pub lines: &'a [RefLine],
}

const FONT: &str = "sans-serif";
const SIZE: (u32, u32) = (960, 600);

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font parses by construction; a failure would only lose PNG text.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// Writes `<stem>.svg` and `<stem>.png`; returns both paths.
pub fn line_chart(stem: &Path, chart: &Chart) -> Result<[PathBuf; 2]> {
    line_chart_with_bands(stem, chart, &[])
}

/// [`line_chart`] with a shaded band and vertical bars at its points in the colour of its series for each of `bands`.
pub fn line_chart_with_bands(stem: &Path, chart: &Chart, bands: &[Band]) -> Result<[PathBuf; 2]> {
    register_font();
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    {
        let root = SVGBackend::new(&svg, SIZE).into_drawing_area();
        draw(&root, chart, bands).with_context(|| format!("drawing {}", svg.display()))?;
        root.present()
            .map_err(|e| anyhow::anyhow!("writing {}: {e}", svg.display()))?;
    }
    {
        let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
        draw(&root, chart, bands).with_context(|| format!("drawing {}", png.display()))?;
        root.present()
            .map_err(|e| anyhow::anyhow!("writing {}: {e}", png.display()))?;
    }
    Ok([svg, png])
}

fn palette(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart,
    bands: &[Band],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e:?}");
    root.fill(&WHITE).map_err(err)?;
    let pts = chart.series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    let band_ends = bands
        .iter()
        .flat_map(|b| b.points.iter())
        .flat_map(|&(_, lo, hi)| [lo, hi]);
    for y in band_ends.filter(|y| y.is_finite()) {
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    for l in chart.lines {
        if l.y.is_finite() {
            y0 = y0.min(l.y);
            y1 = y1.max(l.y);
        }
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let pad = ((y1 - y0) * 0.05).max(1e-6);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let mut ctx = ChartBuilder::on(root)
        .caption(chart.title, (FONT, 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    ctx.configure_mesh()
        .light_line_style(RGBColor(238, 238, 238))
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .draw()
        .map_err(err)?;
    for band in bands {
        let color = palette(band.series);
        let points: Vec<(f64, f64, f64)> = band
            .points
            .iter()
            .copied()
            .filter(|(x, lo, hi)| x.is_finite() && lo.is_finite() && hi.is_finite())
            .collect();
        let outline: Vec<(f64, f64)> = points
            .iter()
            .map(|&(x, _, hi)| (x, hi))
            .chain(points.iter().rev().map(|&(x, lo, _)| (x, lo)))
            .collect();
        ctx.draw_series(std::iter::once(Polygon::new(
            outline,
            color.mix(0.12).filled(),
        )))
        .map_err(err)?;
        ctx.draw_series(
            points
                .iter()
                .map(|&(x, lo, hi)| PathElement::new(vec![(x, lo), (x, hi)], color.mix(0.6))),
        )
        .map_err(err)?;
    }
    for (i, s) in chart.series.iter().enumerate() {
        let color = palette(i);
        ctx.draw_series(LineSeries::new(
            s.points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite()),
            color.stroke_width(2),
        ))
        .map_err(err)?
        .label(s.name.clone())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
    }
    for l in chart.lines.iter().filter(|l| l.y.is_finite()) {
        let style = BLACK.stroke_width(1);
        ctx.draw_series(DashedLineSeries::new(
            vec![(x0, l.y), (x1, l.y)],
            8,
            5,
            style,
        ))
        .map_err(err)?
        .label(l.name.clone())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    if !chart.series.is_empty() || !chart.lines.is_empty() {
        ctx.configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_svg_and_png_with_text() {
        let dir = tempfile::tempdir().unwrap();
        let series = [Series {
            name: "a".into(),
            points: vec![(0.0, 1.0), (1.0, 2.0), (2.0, 1.5)],
        }];
        let lines = [RefLine {
            name: "optimum".into(),
            y: 2.0,
        }];
        let chart = Chart {
            title: "Test",
            x_label: "x",
            y_label: "y",
            series: &series,
            lines: &lines,
        };
        let [svg, png] = line_chart(&dir.path().join("c"), &chart).unwrap();
        let text = std::fs::read_to_string(svg).unwrap();
        assert!(text.contains("<svg") && text.contains("optimum"));
        let bytes = std::fs::read(png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
    }

    #[test]
    fn bands_are_drawn_and_widen_the_range() {
        let dir = tempfile::tempdir().unwrap();
        let series = [Series {
            name: "a".into(),
            points: vec![(0.0, 0.5), (10.0, 0.6)],
        }];
        let bands = [Band {
            series: 0,
            points: vec![(0.0, 0.2, 0.8), (10.0, 0.3, 0.9)],
        }];
        let chart = Chart {
            title: "Bands",
            x_label: "x",
            y_label: "y",
            series: &series,
            lines: &[],
        };
        let [plain, _] = line_chart(&dir.path().join("plain"), &chart).unwrap();
        let [banded, png] =
            line_chart_with_bands(&dir.path().join("band"), &chart, &bands).unwrap();
        let (plain, banded) = (
            std::fs::read_to_string(plain).unwrap(),
            std::fs::read_to_string(banded).unwrap(),
        );
        assert!(!plain.contains("<polygon") && banded.contains("<polygon"));
        // The y axis reaches the band's ends: a tick from 0.2 is labelled only with the band.
        let labelled = |svg: &str, label: &str| svg.lines().any(|l| l.trim() == label);
        assert!(labelled(&banded, "0.2") && !labelled(&plain, "0.2"));
        assert!(
            labelled(&plain, "0.55"),
            "the plain chart's ticks are found the same way"
        );
        assert!(std::fs::read(png).unwrap().starts_with(b"\x89PNG"));
    }
}
