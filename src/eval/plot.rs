//! SVG plots (plotters with its pure-Rust SVG backend): the study's
//! log-log RMSE plots, a 2D projection with its elementary-interval grid,
//! and a heatmap of pairwise t-values.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{Row, fit_slope};
use crate::error::{Error, Result};
use crate::net::DigitalNet;
use crate::points::{Order, PointStream, fraction_to_f64};
use crate::verify::{VerifyOptions, verify};

/// The colour of elementary-interval grid lines in [`projection_svg`]
/// (tests count the lines by it).
pub const GRID_COLOUR: RGBColor = RGBColor(200, 30, 30);

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Internal(format!("plotting failed: {e}"))
}

const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// One log-log chart: a series per sampler of (x, rmse), joined in order
/// of x (so noisy timings never zigzag back), the fitted slope in its
/// legend unless `slopes` is false (a degenerate case).
fn loglog(
    title: &str,
    x_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    slopes: bool,
) -> Result<String> {
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.1.iter().copied())
        .filter(|p| p.0 > 0.0 && p.1 > 0.0)
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in &all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if all.is_empty() {
        (x0, x1, y0, y1) = (1.0, 10.0, 1e-3, 1.0);
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(
                (x0 / 1.5..x1 * 1.5).log_scale(),
                (y0 / 2.0..y1 * 2.0).log_scale(),
            )
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc("RMSE")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(plot_err)?;
        for (i, (name, pts)) in series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let mut pts: Vec<(f64, f64)> = pts
                .iter()
                .copied()
                .filter(|p| p.0 > 0.0 && p.1 > 0.0)
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = match fit_slope(&pts) {
                Some(s) if slopes => format!("{name} (slope {s:.2})"),
                _ => name.clone(),
            };
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .map_err(plot_err)?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(plot_err)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerLeft)
            .draw()
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

/// Write `DIR/<integrand>_d<dims>_n.svg` (RMSE against N) and
/// `..._time.svg` (RMSE against seconds) for every integrand and dimension
/// in `rows`. Returns the paths written.
pub fn report_plots(rows: &[Row], dir: &Path) -> Result<Vec<PathBuf>> {
    let mut groups: BTreeMap<(String, usize), BTreeMap<String, Vec<&Row>>> = BTreeMap::new();
    for r in rows {
        groups
            .entry((r.integrand.clone(), r.dims))
            .or_default()
            .entry(r.sampler.clone())
            .or_default()
            .push(r);
    }
    let mut written = Vec::new();
    let bad = super::degenerate_cases(rows);
    for ((integrand, dims), by_sampler) in &groups {
        let degenerate = bad.contains(&(integrand.clone(), *dims));
        for (suffix, label, x_of) in [
            ("n", "N (points)", (|r: &Row| r.n as f64) as fn(&Row) -> f64),
            (
                "time",
                "seconds per estimate (generation + evaluation, median of runs over 20 ms)",
                |r: &Row| r.seconds,
            ),
        ] {
            // A deterministic sampler's curve is one estimate's error.
            let series: Vec<(String, Vec<(f64, f64)>)> = by_sampler
                .iter()
                .map(|(s, rs)| {
                    let name = if rs.iter().any(|r| r.deterministic) {
                        format!("{s} (deterministic: one estimate)")
                    } else {
                        s.clone()
                    };
                    (name, rs.iter().map(|r| (x_of(r), r.rmse)).collect())
                })
                .collect();
            let what = if suffix == "n" { "N" } else { "run time" };
            let title = if degenerate {
                format!(
                    "{integrand}, {dims}D: RMSE against {what} (degenerate: no sampler below relative RMSE 0.5; no slopes)"
                )
            } else {
                format!("{integrand}, {dims}D: RMSE against {what}")
            };
            let svg = loglog(&title, label, &series, !degenerate)?;
            let path = dir.join(format!("{integrand}_d{dims}_{suffix}.svg"));
            std::fs::write(&path, svg)
                .map_err(|e| Error::io(format!("writing {}", path.display()), e))?;
            written.push(path);
        }
    }
    Ok(written)
}

/// How a plot names a dimension: its index in the source (the user's
/// numbering) and, when it has one, its name.
#[derive(Clone, Debug, Default)]
pub struct DimLabels {
    /// The source index of each dimension of the net plotted.
    pub index: Vec<usize>,
    /// A name per dimension of the net plotted, when there are names.
    pub names: Option<Vec<String>>,
}

impl DimLabels {
    /// Labels for a net's own dimensions `0..s`, no names.
    pub fn plain(s: usize) -> Self {
        DimLabels {
            index: (0..s).collect(),
            names: None,
        }
    }

    fn short(&self, j: usize) -> String {
        self.index.get(j).copied().unwrap_or(j).to_string()
    }

    fn long(&self, j: usize) -> String {
        match self.names.as_ref().and_then(|n| n.get(j)) {
            Some(n) if *n != self.short(j) => format!("{} ({n})", self.short(j)),
            _ => self.short(j),
        }
    }
}

/// The colour of t in a heatmap scale 0..=max (blue for 0, red for max).
pub fn heat_colour(t: usize, max: usize) -> RGBColor {
    let v = t as f64 / max.max(1) as f64;
    RGBColor(
        (40.0 + 215.0 * v) as u8,
        (90.0 + 110.0 * (1.0 - v) * v * 4.0).min(200.0) as u8,
        (255.0 * (1.0 - v)) as u8,
    )
}

/// Most boxes [`projection_svg`] marks as holding the wrong count.
pub const MAX_MARKED: usize = 4096;

/// The boxes of a `nx` x `ny` grid over `pts` that do not hold `want`
/// points: (column, row, whether it holds fewer), the first
/// [`MAX_MARKED`] of them, and how many there are in all.
fn off_boxes(
    net: &DigitalNet,
    pts: &[(f64, f64)],
    (nx, ny): (u64, u64),
    want: u64,
) -> (Vec<(u64, u64, bool)>, usize) {
    let b = net.base() as u64;
    let mut count = vec![0u64; (nx * ny) as usize];
    // Coordinates are multiples of b^-rows; half of that keeps a point on a
    // box's edge in the box above it where b^-d is not exact in binary
    // floating point (base 2 is exact).
    let eps = if b == 2 {
        0.0
    } else {
        0.5 / (b as f64).powi(net.n_rows() as i32)
    };
    for &(x, y) in pts {
        let cx = (((x + eps) * nx as f64) as u64).min(nx - 1);
        let cy = (((y + eps) * ny as f64) as u64).min(ny - 1);
        count[(cy * nx + cx) as usize] += 1;
    }
    let mut off = Vec::new();
    let mut n_off = 0usize;
    for (k, &c) in count.iter().enumerate() {
        if c != want {
            n_off += 1;
            if off.len() < MAX_MARKED {
                off.push((k as u64 % nx, k as u64 / nx, c < want));
            }
        }
    }
    (off, n_off)
}

/// The 2D projection of the net's b^m points on dimensions `i`, `j`, with
/// the grid of elementary intervals of shape (`d1`, `d2`) drawn over it
/// (b^d1 - 1 vertical and b^d2 - 1 horizontal lines in [`GRID_COLOUR`]).
/// The title names the dimensions as `labels` give them and, where the
/// net is the first columns of a larger one (`of_m`: its m), says so; the
/// caption gives the projection's t-value and what the grid is.
pub fn projection_svg(
    net: &DigitalNet,
    i: usize,
    j: usize,
    shape: (usize, usize),
    labels: &DimLabels,
    of_m: Option<usize>,
) -> Result<String> {
    let n = net.n_points();
    if n > 1 << 20 {
        return Err(Error::invalid(format!(
            "{n} points are too many to plot: keep fewer columns (at most 2^20 points)"
        )));
    }
    let b = net.base() as u64;
    let (d1, d2) = shape;
    if d1 > 12 || d2 > 12 || b.pow((d1.max(d2)) as u32) > 4096 {
        return Err(Error::invalid(format!(
            "shape ({d1}, {d2}) draws too many grid lines: at most b^d <= 4096 lines each way"
        )));
    }
    let t = crate::verify::t_value(net, &[i, j])?;
    let mut st = PointStream::new(net, &[i, j], n as u64, Order::Natural)?;
    let mut p = [0u64; 2];
    let mut pts = Vec::with_capacity(n as usize);
    while st.next_into(&mut p).is_some() {
        pts.push((fraction_to_f64(p[0]), fraction_to_f64(p[1])));
    }
    let m = net.n_cols();
    let grid = (b.pow(d1 as u32), b.pow(d2 as u32));
    let (off, caption) = box_caption(net, &pts, shape, grid);
    let title = format!(
        "dims {} x {}: {b}^{m} = {n} points{}, t = {t}",
        labels.long(i),
        labels.long(j),
        match of_m {
            Some(full) if full > m => format!(" (the first of {b}^{full}; --m for more)"),
            _ => String::new(),
        }
    );
    let caption = format!("{caption}; the pair has t = {t}");
    let axes = (
        format!("dimension {}", labels.long(i)),
        format!("dimension {}", labels.long(j)),
    );
    draw_projection(&pts, grid, &off, [title, caption], axes)
}

/// The boxes of the grid `(nx, ny)` of shape `(d1, d2)` that hold the
/// wrong count of `pts` (at most [`MAX_MARKED`]), and the caption that
/// says what the grid is and how many boxes are wrong.
fn box_caption(
    net: &DigitalNet,
    pts: &[(f64, f64)],
    (d1, d2): (usize, usize),
    (nx, ny): (u64, u64),
) -> (Vec<(u64, u64, bool)>, String) {
    let b = net.base() as u64;
    let m = net.n_cols();
    if d1 + d2 > m {
        let caption = format!(
            "grid: elementary intervals of shape ({d1}, {d2}), {b}^{d1} x {b}^{d2} boxes, boxes finer than the points in a (0, m, 2)-net"
        );
        return (Vec::new(), caption);
    }
    let want = b.pow((m - d1 - d2) as u32);
    let (off, n_off) = off_boxes(net, pts, (nx, ny), want);
    let marks = match n_off {
        0 => "; every box holds exactly that".to_string(),
        k if k <= MAX_MARKED => format!("; {k} boxes do not (red: fewer, blue: more)"),
        k => format!("; {k} boxes do not (the first {MAX_MARKED} marked: red fewer, blue more)"),
    };
    let plural = if m - d1 - d2 == 0 { "" } else { "s" };
    let caption = format!(
        "grid: elementary intervals of shape ({d1}, {d2}), {b}^{d1} x {b}^{d2} boxes, {want} point{plural} per box in a (0, m, 2)-net{marks}"
    );
    (off, caption)
}

/// The SVG of [`projection_svg`]: `[title, caption]` above and below the
/// points `pts` on the grid `(nx, ny)` with the boxes `off` shaded (red:
/// fewer points than a net's, blue: more), its axes named `axes`.
fn draw_projection(
    pts: &[(f64, f64)],
    (nx, ny): (u64, u64),
    off: &[(u64, u64, bool)],
    [title, caption]: [String; 2],
    (x_desc, y_desc): (String, String),
) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 800)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let (top, rest) = root.split_vertically(40);
        top.draw(&Text::new(title, (16, 10), ("sans-serif", 20).into_font()))
            .map_err(plot_err)?;
        let (plot, foot) = rest.split_vertically(720);
        let mut chart = ChartBuilder::on(&plot)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0f64..1f64, 0f64..1f64)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .draw()
            .map_err(plot_err)?;
        let (fx, fy) = (1.0 / nx as f64, 1.0 / ny as f64);
        chart
            .draw_series(off.iter().map(|&(cx, cy, fewer)| {
                let colour = if fewer { RED.mix(0.25) } else { BLUE.mix(0.25) };
                let (x, y) = (cx as f64 * fx, cy as f64 * fy);
                Rectangle::new([(x, y), (x + fx, y + fy)], colour.filled())
            }))
            .map_err(plot_err)?;
        let grid = GRID_COLOUR.stroke_width(1);
        chart
            .draw_series((1..nx).map(|k| {
                let x = k as f64 / nx as f64;
                PathElement::new(vec![(x, 0.0), (x, 1.0)], grid)
            }))
            .map_err(plot_err)?;
        chart
            .draw_series((1..ny).map(|k| {
                let y = k as f64 / ny as f64;
                PathElement::new(vec![(0.0, y), (1.0, y)], grid)
            }))
            .map_err(plot_err)?;
        let r = if pts.len() <= 1024 { 3 } else { 1 };
        chart
            .draw_series(pts.iter().map(|&q| Circle::new(q, r, BLACK.filled())))
            .map_err(plot_err)?;
        foot.draw(&Text::new(
            caption,
            (16, 12),
            ("sans-serif", 14).into_font(),
        ))
        .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

/// `t[i][j]`: the t of the pair (i, j), the diagonal each dimension's own.
fn pair_t_grid(net: &DigitalNet) -> Result<Vec<Vec<usize>>> {
    let s = net.n_dims();
    let rep = verify(net, &VerifyOptions::default(), &|_| {})?;
    let mut t = vec![vec![0usize; s]; s];
    for p in &rep.projections {
        match p.dims.as_slice() {
            [a] => t[*a][*a] = p.t,
            [a, b] => {
                t[*a][*b] = p.t;
                t[*b][*a] = p.t;
            }
            _ => {}
        }
    }
    Ok(t)
}

/// The heatmap's two title lines.
fn heatmap_title(top: &DrawingArea<SVGBackend<'_>, Shift>, net: &DigitalNet) -> Result<()> {
    top.draw(&Text::new(
        format!(
            "t-values of pairs: base {}, m = {} (the first {}^{} points), s = {}",
            net.base(),
            net.n_cols(),
            net.base(),
            net.n_cols(),
            net.n_dims()
        ),
        (16, 8),
        ("sans-serif", 20).into_font(),
    ))
    .map_err(plot_err)?;
    top.draw(&Text::new(
        "cell (i, j): t of the pair; diagonal (i, i): the 1-D t of dimension i".to_string(),
        (16, 34),
        ("sans-serif", 14).into_font(),
    ))
    .map_err(plot_err)?;
    Ok(())
}

/// The pairs' t-values as coloured cells, with their numbers up to 32
/// dimensions.
fn heat_cells<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, HeatCoord>,
    t: &[Vec<usize>],
    max_t: usize,
) -> Result<()> {
    let s = t.len();
    chart
        .draw_series(
            (0..s)
                .flat_map(|a| (0..s).map(move |b| (a, b)))
                .map(|(a, b)| {
                    Rectangle::new(
                        [
                            (SegmentValue::Exact(a as i32), SegmentValue::Exact(b as i32)),
                            (
                                SegmentValue::Exact(a as i32 + 1),
                                SegmentValue::Exact(b as i32 + 1),
                            ),
                        ],
                        heat_colour(t[a][b], max_t).filled(),
                    )
                }),
        )
        .map_err(plot_err)?;
    if s <= 32 {
        let fs = if s <= 16 { 13 } else { 9 };
        chart
            .draw_series(
                (0..s)
                    .flat_map(|a| (0..s).map(move |b| (a, b)))
                    .map(|(a, b)| {
                        Text::new(
                            t[a][b].to_string(),
                            (
                                SegmentValue::CenterOf(a as i32),
                                SegmentValue::CenterOf(b as i32),
                            ),
                            ("sans-serif", fs)
                                .into_font()
                                .color(&WHITE)
                                .pos(Pos::new(HPos::Center, VPos::Center)),
                        )
                    }),
            )
            .map_err(plot_err)?;
    }
    Ok(())
}

/// The heatmap's coordinates: dimension i by dimension j, as segments.
type HeatCoord = Cartesian2d<
    plotters::coord::ranged1d::SegmentedCoord<plotters::coord::types::RangedCoordi32>,
    plotters::coord::ranged1d::SegmentedCoord<plotters::coord::types::RangedCoordi32>,
>;

/// A heatmap's colour bar: one swatch per t value 0..=max_t, its value
/// beside it, within a bar at most `size - 80` high.
fn colour_bar(bar: &DrawingArea<SVGBackend<'_>, Shift>, max_t: usize, size: u32) -> Result<()> {
    let bar_h = (size - 80).min(36 * (max_t as u32 + 1));
    let sw = bar_h / (max_t as u32 + 1);
    bar.draw(&Text::new("t", (20, 8), ("sans-serif", 16).into_font()))
        .map_err(plot_err)?;
    for v in 0..=max_t {
        let y0 = 30 + (max_t - v) as i32 * sw as i32;
        bar.draw(&Rectangle::new(
            [(20, y0), (50, y0 + sw as i32)],
            heat_colour(v, max_t).filled(),
        ))
        .map_err(plot_err)?;
        bar.draw(&Text::new(
            format!("t = {v}"),
            (58, y0 + sw as i32 / 2 - 6),
            ("sans-serif", 12).into_font(),
        ))
        .map_err(plot_err)?;
    }
    Ok(())
}

/// A heatmap of the t-values of all pairs of dimensions, the diagonal the
/// one-dimensional t of each, with a colour bar of the t scale, the axes
/// labelled with the dimensions as `labels` give them (ticks at cell
/// centres; every one up to 64 dimensions, evenly spaced past that) and
/// the values written in the cells when they fit (up to 32 dimensions).
pub fn t_heatmap_svg(net: &DigitalNet, labels: &DimLabels) -> Result<String> {
    let s = net.n_dims();
    if s > 256 {
        return Err(Error::invalid(format!(
            "{s} dimensions are too many for a heatmap: select at most 256"
        )));
    }
    let t = pair_t_grid(net)?;
    let max_t = t.iter().flatten().copied().max().unwrap_or(0).max(1);
    let size = 820u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (size + 130, size + 70)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let (top, rest) = root.split_vertically(60);
        heatmap_title(&top, net)?;
        let (cells, bar) = rest.split_horizontally(size);
        let step = if s <= 64 { 1 } else { s.div_ceil(32) };
        // Up to 32 named dimensions the names go beside the y ticks and,
        // turned upright, under the x ticks.
        let named = labels.names.is_some() && s <= 32;
        let mut chart = ChartBuilder::on(&cells)
            .margin(10)
            .x_label_area_size(if named {
                130
            } else if s <= 64 {
                50
            } else {
                40
            })
            .y_label_area_size(if named { 110 } else { 50 })
            .build_cartesian_2d(
                (0..s as i32 - 1).into_segmented(),
                (0..s as i32 - 1).into_segmented(),
            )
            .map_err(plot_err)?;
        let lab = |v: &SegmentValue<i32>, long: bool| -> String {
            match v {
                SegmentValue::CenterOf(k)
                    if (*k as usize) < s && (*k as usize).is_multiple_of(step) =>
                {
                    if long && s <= 32 {
                        labels.long(*k as usize)
                    } else {
                        labels.short(*k as usize)
                    }
                }
                _ => String::new(),
            }
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(s.min(64))
            .y_labels(s.min(64))
            .x_label_formatter(&|v| lab(v, false))
            .y_label_formatter(&|v| lab(v, true))
            .x_label_style(("sans-serif", if s <= 32 { 12 } else { 9 }))
            .y_label_style(("sans-serif", if s <= 32 { 12 } else { 9 }))
            .x_desc("dimension i")
            .y_desc("dimension j")
            .draw()
            .map_err(plot_err)?;
        if let (true, Some(names)) = (named, labels.names.as_ref()) {
            for (k, name) in names.iter().enumerate().take(s) {
                let (x, y) = chart
                    .backend_coord(&(SegmentValue::CenterOf(k as i32), SegmentValue::Exact(0)));
                root.draw(&Text::new(
                    name.clone(),
                    (x + 5, y + 24),
                    ("sans-serif", 12)
                        .into_font()
                        .transform(FontTransform::Rotate90),
                ))
                .map_err(plot_err)?;
            }
        }
        heat_cells(&mut chart, &t, max_t)?;
        colour_bar(&bar, max_t, size)?;
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}
