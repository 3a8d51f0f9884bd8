//! Scatter plots of a study: a figure (or the score) against a parameter, and the Pareto
//! front. A discrete parameter gets a categorical axis (a tick and name per value, the
//! points spread a little about it); points can be coloured by a discrete choice, with
//! the legend outside the data; in an HTML report every point shows its design on
//! hover and links to that design's map when it has one.
//!
//! Axis labels carry their units (m, m^2, ...; none for counts, choices and ratios).

use plotters::prelude::*;

use super::plot::{BEHIND, Legend, Marker, PlotError, SINGULAR, err};

/// The x axis: its label, and for a discrete parameter the tick positions and names.
#[derive(Debug, Clone, Default)]
pub struct XAxis {
    pub label: String,
    /// (position, name) of every value of a discrete parameter; None for a continuous one.
    pub ticks: Option<Vec<(f64, String)>>,
}

/// Points coloured by a discrete choice: point i in colour `of[i]`, named `names[of[i]]`.
#[derive(Debug, Clone, Default)]
pub struct Groups {
    pub title: String,
    pub names: Vec<String>,
    pub of: Vec<usize>,
}

/// What each point stands for: a hover text, and a link target (a map's anchor).
#[derive(Debug, Clone, Default)]
pub struct PointInfo {
    pub hover: String,
    pub link: Option<String>,
}

/// A scatter plot to draw.
#[derive(Debug, Clone, Default)]
pub struct Scatter<'a> {
    pub title: &'a str,
    pub x: XAxis,
    pub ylabel: &'a str,
    /// The points (non-finite ones skipped), in their group's colour (one colour
    /// without `groups`).
    pub points: &'a [(f64, f64)],
    pub groups: Option<&'a Groups>,
    /// Points drawn in red and joined in x order (a Pareto front, a best-so-far line).
    pub highlight: &'a [(f64, f64)],
    /// Whether the highlight's points are drawn as dots (else only the line).
    pub highlight_dots: bool,
    /// `info[i]`, when given for every point, becomes point i's hover text and link.
    pub info: &'a [PointInfo],
}

/// Draw `sc` as SVG.
pub fn scatter(sc: &Scatter<'_>) -> Result<String, PlotError> {
    let Scatter {
        title,
        x,
        ylabel,
        points,
        groups,
        highlight,
        highlight_dots,
        info,
    } = sc;
    let (title, ylabel, points, groups, highlight, info) =
        (*title, *ylabel, *points, *groups, *highlight, *info);
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    // Points of a discrete axis spread over +-0.15 about their value (deterministic).
    let spread = |i: usize, p: (f64, f64)| {
        if x.ticks.is_some() {
            let f = (i as f64 * 0.618_034).fract();
            (p.0 + 0.3 * (f - 0.5), p.1)
        } else {
            p
        }
    };
    let drawn: Vec<(usize, (f64, f64))> = points
        .iter()
        .enumerate()
        .filter(|(_, p)| finite(p))
        .map(|(i, p)| (i, spread(i, *p)))
        .collect();
    let ys: Vec<f64> = drawn
        .iter()
        .map(|(_, p)| p.1)
        .chain(highlight.iter().filter(|p| finite(p)).map(|p| p.1))
        .collect();
    let (x0, x1) = match &x.ticks {
        Some(t) if !t.is_empty() => {
            let lo = t.iter().map(|t| t.0).fold(f64::INFINITY, f64::min);
            let hi = t.iter().map(|t| t.0).fold(f64::NEG_INFINITY, f64::max);
            (lo - 0.5, hi + 0.5)
        }
        _ => {
            padded(
                drawn
                    .iter()
                    .map(|(_, p)| p.0)
                    .chain(highlight.iter().filter(|p| finite(p)).map(|p| p.0)),
            )
            .0
        }
    };
    let ((y0, y1), constant) = padded(ys.iter().copied());
    let title = match constant {
        Some(v) => format!("{title} (every design {v:.4})"),
        None => title.to_string(),
    };
    let mut legend = Legend::default();
    if let Some(g) = groups {
        for (k, n) in g.names.iter().enumerate() {
            legend.push(Marker::Dot(colour(k)), format!("{} = {n}", g.title));
        }
    }
    let legend_w = match legend.width() {
        0 => 0,
        w => w + 10,
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (520 + legend_w, 380)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&title, ("sans-serif", 16))
            .margin(10)
            .margin_right(10 + legend_w)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let tick_name = |v: &f64| match &x.ticks {
            Some(t) => t
                .iter()
                .find(|(at, _)| (at - v).abs() < 1e-6)
                .map_or(String::new(), |(_, n)| n.clone()),
            None => format!("{v:.3}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string(),
        };
        let labels = x.ticks.as_ref().map_or(10, |t| 2 * t.len() + 3);
        chart
            .configure_mesh()
            .x_desc(&x.label)
            .y_desc(ylabel)
            .x_labels(labels)
            .x_label_formatter(&tick_name)
            .draw()
            .map_err(err)?;
        let of = |i: usize| groups.and_then(|g| g.of.get(i).copied()).unwrap_or(0);
        chart
            .draw_series(drawn.iter().map(|&(i, p)| {
                let c = if groups.is_some() {
                    colour(of(i))
                } else {
                    BEHIND.mix(0.7)
                };
                Circle::new(p, 3, c.filled())
            }))
            .map_err(err)?;
        let mut front: Vec<(f64, f64)> = highlight.iter().filter(|p| finite(p)).copied().collect();
        if !front.is_empty() {
            front.sort_by(|a, b| a.0.total_cmp(&b.0));
            chart
                .draw_series(std::iter::once(PathElement::new(
                    front.clone(),
                    SINGULAR.stroke_width(1),
                )))
                .map_err(err)?;
            if *highlight_dots {
                chart
                    .draw_series(front.iter().map(|&p| Circle::new(p, 4, SINGULAR.filled())))
                    .map_err(err)?;
            }
        }
        // To the right of the plotting area, outside the data.
        legend.draw(&root, &chart)?;
        root.present().map_err(err)?;
    }
    let info: Vec<&PointInfo> = drawn.iter().filter_map(|(i, _)| info.get(*i)).collect();
    Ok(if info.len() == drawn.len() && !info.is_empty() {
        annotate(&svg, &info)
    } else {
        svg
    })
}

/// The padded range of `values`, and the value when all are equal (a constant figure
/// gets a range from 0, or about its value, instead of one around zero).
fn padded(values: impl Iterator<Item = f64>) -> ((f64, f64), Option<f64>) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return ((0.0, 1.0), None);
    }
    if hi - lo <= 1e-12 * lo.abs().max(1.0) {
        let v = lo;
        let r = if v == 0.0 {
            (0.0, 1.0)
        } else {
            let d = 0.1 * v.abs();
            (v - d, v + d)
        };
        return (r, Some(v));
    }
    let pad = 0.05 * (hi - lo);
    ((lo - pad, hi + pad), None)
}

fn colour(k: usize) -> RGBAColor {
    Palette99::pick(k).to_rgba()
}

/// The first `info.len()` circles of `svg` (the points, drawn first and in order) with
/// a hover title and, where given, a link.
fn annotate(svg: &str, info: &[&PointInfo]) -> String {
    let mut out = String::with_capacity(svg.len() + 64 * info.len());
    let mut rest = svg;
    for pi in info {
        let Some(at) = rest.find("<circle") else {
            break;
        };
        let Some(end) = rest[at..].find("/>").map(|e| at + e) else {
            break;
        };
        out.push_str(&rest[..at]);
        let title = format!("<title>{}</title>", escape(&pi.hover));
        let circle = format!("{}>{title}</circle>", &rest[at..end]);
        match &pi.link {
            Some(href) => {
                out.push_str(&format!("<a href=\"{}\">{circle}</a>", escape(href)));
            }
            None => out.push_str(&circle),
        }
        rest = &rest[end + 2..];
    }
    out.push_str(rest);
    out
}

/// `s` as HTML or XML text (and attribute values).
pub(super) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_discrete_axis_names_its_values_and_points_carry_their_design() {
        let x = XAxis {
            label: "t3".into(),
            ticks: Some(vec![(0.0, "prismatic".into()), (1.0, "revolute".into())]),
        };
        let groups = Groups {
            title: "joints".into(),
            names: vec!["3".into(), "4".into()],
            of: vec![0, 1, 0],
        };
        let info: Vec<PointInfo> = (0..3)
            .map(|i| PointInfo {
                hover: format!("design {i}"),
                link: (i == 1).then(|| "#design-1".to_string()),
            })
            .collect();
        let svg = scatter(&Scatter {
            title: "score against t3",
            x,
            ylabel: "score",
            points: &[(0.0, 1.0), (1.0, 2.0), (1.0, 3.0)],
            groups: Some(&groups),
            info: &info,
            ..Scatter::default()
        })
        .unwrap();
        assert!(
            svg.contains("\nprismatic\n") && svg.contains("\nrevolute\n"),
            "{svg}"
        );
        assert!(svg.contains("joints = 3") && svg.contains("joints = 4"));
        assert_eq!(svg.matches("<title>design").count(), 3);
        assert_eq!(svg.matches("<a href=\"#design-1\">").count(), 1);
        // No fractional ticks named on a categorical axis.
        assert!(!svg.contains("\n0.5\n") && !svg.contains("\n-0.5\n"));
    }

    #[test]
    fn a_constant_figure_gets_a_range_from_zero_and_says_so() {
        let svg = scatter(&Scatter {
            title: "w0 against l1",
            x: XAxis {
                label: "l1 (m)".into(),
                ticks: None,
            },
            ylabel: "w0 (m^2)",
            points: &[(0.5, 0.0), (0.7, 0.0)],
            ..Scatter::default()
        })
        .unwrap();
        assert!(svg.contains("every design 0.0000"), "{svg}");
        assert!(!svg.contains("\n-1\n") && !svg.contains("\n-0.5\n"));
    }
}
