//! Plots (SVG, drawn with plotters) and self-contained HTML reports.

use plotters::prelude::*;

/// One line of a plot.
pub struct Series<'a> {
    pub label: &'a str,
    pub y: &'a [f64],
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// A line plot of several series against `x`, as an SVG document.
pub fn line_plot_svg(title: &str, x: &[f64], series: &[Series], x_label: &str, y_label: &str) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 320)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (x0, x1) = bounds(x);
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in series {
            let (a, b) = bounds(s.y);
            lo = lo.min(a);
            hi = hi.max(b);
        }
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            lo -= 1.0;
            hi += 1.0;
        }
        let pad = 0.05 * (hi - lo);
        let chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad));
        let Ok(mut chart) = chart else { return svg_placeholder(title) };
        let _ = chart.configure_mesh().x_desc(x_label).y_desc(y_label).draw();
        // Thin long series to about 4000 points per line for a readable, small SVG.
        let stride = (x.len() / 4000).max(1);
        for (i, s) in series.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            let pts = x.iter().zip(s.y.iter()).step_by(stride).map(|(a, b)| (*a, *b));
            if let Ok(a) = chart.draw_series(LineSeries::new(pts, c.stroke_width(1))) {
                a.label(s.label).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
            }
        }
        if series.len() > 1 {
            let _ = chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw();
        }
        let _ = root.present();
    }
    svg
}

fn bounds(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().cloned().filter(|x| x.is_finite()).fold(f64::INFINITY, f64::min);
    let hi = v.iter().cloned().filter(|x| x.is_finite()).fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() && hi > lo {
        (lo, hi)
    } else if lo.is_finite() {
        (lo - 1.0, lo + 1.0)
    } else {
        (0.0, 1.0)
    }
}

fn svg_placeholder(title: &str) -> String {
    format!(
        "<svg xmlns='http://www.w3.org/2000/svg' width='900' height='40'><text x='10' y='25'>{} (no data)</text></svg>",
        escape(title)
    )
}

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// A self-contained HTML page: a title, a preformatted summary and inline SVG figures.
pub fn html_page(title: &str, summary: &str, figures: &[String]) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>");
    h.push_str(&escape(title));
    h.push_str("</title><style>body{font-family:sans-serif;margin:2em;max-width:960px}pre{background:#f4f4f4;padding:1em;overflow-x:auto}</style></head><body>\n<h1>");
    h.push_str(&escape(title));
    h.push_str("</h1>\n<pre>");
    h.push_str(&escape(summary));
    h.push_str("</pre>\n");
    for f in figures {
        h.push_str("<div>");
        h.push_str(f);
        h.push_str("</div>\n");
    }
    h.push_str("</body></html>\n");
    h
}
