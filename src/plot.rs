//! PNG plots of training runs (SPEC 9): learning curves (episode length mean ± std and success
//! rate against environment steps, several runs on one figure), trajectories over the regions,
//! and sub-policy arrow maps.
//!
//! Text needs a TrueType font, found at run time (nothing is embedded or downloaded): the file
//! `TLC_FONT` names, else DejaVu Sans or Liberation Sans where Debian, Fedora and macOS put
//! them. Without one the plots are drawn without text (`TLC_FONT=none` asks for that).
//! Files are written to a temporary name and renamed, so a plot is whole or absent.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, ErrorKind, Result};

/// One curve of a learning-curve figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The legend entry.
    pub label: String,
    /// Its points, in the order of training.
    pub points: Vec<CurvePoint>,
}

/// A point of a learning curve: the episodes that ended in one window of training.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Environment steps so far (every learner's common axis).
    pub env_steps: f64,
    /// The episodes' mean length.
    pub length_mean: f64,
    /// Its standard deviation.
    pub length_std: f64,
    /// The fraction that succeeded.
    pub success: f64,
}

/// A region drawn under trajectories and arrows: a name and the cells where it holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// The predicate's name.
    pub name: String,
    /// `cells[y * size + x]`: whether the predicate holds at (x, y).
    pub cells: Vec<bool>,
}

/// One panel of an arrow map: the greedy action of every cell with the automaton states fixed.
#[derive(Clone, Debug, PartialEq)]
pub struct ArrowPanel {
    /// The panel's title (the automaton states).
    pub title: String,
    /// `actions[y * size + x]`: the grid action (0 stay, 1 left, 2 right, 3 up, 4 down).
    pub actions: Vec<usize>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

const FONT: &str = "sans-serif";

/// Whether a font was found (and registered with plotters).
pub fn has_font() -> bool {
    static FOUND: OnceLock<bool> = OnceLock::new();
    *FOUND.get_or_init(|| {
        let named = std::env::var_os("TLC_FONT");
        if named.as_deref() == Some("none".as_ref()) {
            return false;
        }
        let candidates: Vec<std::path::PathBuf> = named
            .map(Into::into)
            .into_iter()
            .chain(
                [
                    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
                    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
                    "/usr/share/fonts/truetype/liberation2/LiberationSans-Regular.ttf",
                    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
                    "/System/Library/Fonts/Supplemental/Arial.ttf",
                    "/Library/Fonts/Arial.ttf",
                ]
                .map(Into::into),
            )
            .collect();
        for path in candidates {
            if let Ok(bytes) = std::fs::read(&path) {
                // plotters keeps fonts for the whole process
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        false
    })
}

/// Draws into `path` through a temporary file and renames it into place (a device or FIFO is
/// written through, a link followed: [`crate::output::write_with`]).
fn render(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> std::result::Result<(), String>,
) -> Result<()> {
    let fail =
        |e: String| Error::new(ErrorKind::Io, format!("cannot draw `{}`: {e}", path.display()));
    let mut drawn: std::result::Result<(), String> = Ok(());
    crate::output::write_with(path, |tmp| {
        // plotters picks the encoder by extension
        let mut png = tmp.as_os_str().to_owned();
        png.push(".png");
        let png = std::path::PathBuf::from(png);
        // the backend reports a file it cannot create as a debug dump: say it plainly first
        std::fs::File::create(&png)?;
        let result = (|| {
            let root = BitMapBackend::new(&png, size).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            draw(&root)?;
            root.present().map_err(|e| e.to_string())
        })();
        if let Err(e) = result {
            let _ = std::fs::remove_file(&png);
            drawn = Err(e);
            return Err(std::io::Error::other("drawing failed"));
        }
        std::fs::rename(&png, tmp).inspect_err(|_| {
            let _ = std::fs::remove_file(&png);
        })
    })
    .map_err(|e| fail(drawn.clone().err().unwrap_or_else(|| e.to_string())))
}

fn text<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Learning curves against environment steps, one curve per run: episode length mean ± std
/// above (the paper's Figures 6 and 7), the success rate below, so that episodes cut short by
/// a trap do not pass for learning.
pub fn learning_curves(path: &Path, title: &str, curves: &[Curve]) -> Result<()> {
    let finite = |p: &&CurvePoint| p.length_mean.is_finite();
    let points = curves.iter().flat_map(|c| &c.points).filter(finite);
    let (x_max, y_max) = points.fold((1.0f64, 1.0f64), |(x, y), p| {
        (x.max(p.env_steps), y.max(p.length_mean + p.length_std.max(0.0)))
    });
    render(path, (900, 760), |root| {
        let font = has_font();
        let (top, bottom) = root.split_vertically(470);
        for (panel, area) in [(0, &top), (1, &bottom)] {
            let mut builder = ChartBuilder::on(area);
            // room on the right for the last x label, which is centred on the axis's end
            builder.margin(15).margin_right(45);
            if font {
                if panel == 0 {
                    builder.caption(title, (FONT, 22));
                }
                builder.x_label_area_size(45).y_label_area_size(60);
            }
            let y_top = if panel == 0 { y_max * 1.05 } else { 1.05 };
            let mut chart = builder.build_cartesian_2d(0.0..x_max, 0.0..y_top).map_err(text)?;
            let mut mesh = chart.configure_mesh();
            if font {
                let y_name = if panel == 0 { "episode length" } else { "success rate" };
                mesh.x_desc("environment steps").y_desc(y_name).label_style((FONT, 15));
                // steps and lengths are counts: integer labels (`20000`, not `20000.0`)
                mesh.x_label_formatter(&|v| format!("{v:.0}"));
                if panel == 0 {
                    mesh.y_label_formatter(&|v| format!("{v:.0}"));
                } else {
                    mesh.y_label_formatter(&|v| format!("{v:.1}"));
                }
            } else {
                mesh.x_labels(0).y_labels(0);
            }
            mesh.draw().map_err(text)?;
            for (i, curve) in curves.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                let pts: Vec<CurvePoint> =
                    curve.points.iter().copied().filter(|p| finite(&p)).collect();
                let line: Vec<(f64, f64)> =
                    if panel == 0 {
                        let band: Vec<(f64, f64)> =
                            pts.iter()
                                .map(|p| (p.env_steps, p.length_mean + p.length_std))
                                .chain(pts.iter().rev().map(|p| {
                                    (p.env_steps, (p.length_mean - p.length_std).max(0.0))
                                }))
                                .collect();
                        chart.draw_series([Polygon::new(band, color.mix(0.18))]).map_err(text)?;
                        pts.iter().map(|p| (p.env_steps, p.length_mean)).collect()
                    } else {
                        pts.iter().map(|p| (p.env_steps, p.success)).collect()
                    };
                let twin = twin(curves, i);
                let style = color.stroke_width(2);
                let series = match twin {
                    None => chart.draw_series(LineSeries::new(line, style)),
                    Some(_) => chart.draw_series(DashedLineSeries::new(line, 10, 8, style)),
                }
                .map_err(text)?;
                if font && panel == 0 {
                    let label = match twin {
                        None => curve.label.clone(),
                        Some(t) => {
                            format!("{}, dashed: the same curve as {}", curve.label, t.label)
                        }
                    };
                    series
                        .label(label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
            }
            if font && panel == 0 && !curves.is_empty() {
                // a falling length curve leaves the lower left empty
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::LowerLeft)
                    .label_font((FONT, 15))
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()
                    .map_err(text)?;
            }
        }
        Ok(())
    })
}

/// The earlier curve that curve `i` equals point for point, if any: drawn over it, `i` would
/// hide it (the demo's flat and hierarchical runs can learn alike), so `i` is dashed and says so.
fn twin(curves: &[Curve], i: usize) -> Option<&Curve> {
    curves[..i].iter().find(|c| c.points == curves[i].points)
}

/// Draws the regions of a `size`×`size` grid into a panel and returns its chart.
fn grid_panel<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    title: &str,
    size: usize,
    regions: &[Region],
) -> std::result::Result<
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    String,
> {
    let font = has_font();
    let lim = size as f64 - 0.5;
    let mut builder = ChartBuilder::on(area);
    builder.margin(8);
    if font {
        builder.caption(title, (FONT, 16)).x_label_area_size(25).y_label_area_size(25);
    }
    let mut chart = builder.build_cartesian_2d(-0.5..lim, -0.5..lim).map_err(text)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(size).y_labels(size).disable_mesh();
    if font {
        mesh.label_style((FONT, 12)).x_label_formatter(&|v| format!("{v:.0}"));
        mesh.y_label_formatter(&|v| format!("{v:.0}"));
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw().map_err(text)?;
    for (i, region) in regions.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let cells = (0..size * size).filter(|&c| region.cells.get(c) == Some(&true));
        let rects: Vec<(f64, f64)> =
            cells.map(|c| ((c % size) as f64, (c / size) as f64)).collect();
        chart
            .draw_series(rects.iter().map(|&(x, y)| {
                Rectangle::new([(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)], color.mix(0.3).filled())
            }))
            .map_err(text)?;
        if font && !rects.is_empty() {
            let n = rects.len() as f64;
            let cx = rects.iter().map(|r| r.0).sum::<f64>() / n;
            let cy = rects.iter().map(|r| r.1).sum::<f64>() / n;
            let style = TextStyle::from((FONT, 18).into_font()).color(&color);
            chart
                .draw_series([Text::new(region.name.clone(), (cx - 0.15, cy + 0.2), style)])
                .map_err(text)?;
        }
    }
    Ok(chart)
}

/// Trajectories (sequences of cells) over the regions of a grid (the paper's Figure 4): a
/// circle marks each start, a cross each end, a dot each cell visited. Each step is drawn as
/// an arrow shifted to the right of its direction, so a step back along the same edge (into a
/// region and out again) is drawn beside the step forward, not over it; a step that stays
/// draws a ring.
pub fn grid_trajectories(
    path: &Path,
    title: &str,
    size: usize,
    regions: &[Region],
    trajectories: &[Vec<(i64, i64)>],
) -> Result<()> {
    render(path, (640, 640), |root| {
        let mut chart = grid_panel(root, title, size, regions)?;
        let n = trajectories.len().max(1) as f64;
        for (i, cells) in trajectories.iter().enumerate() {
            let color = PALETTE[(i + 3) % PALETTE.len()];
            // a small offset per trajectory keeps overlapping paths apart
            let off = (i as f64 / n - 0.5) * 0.2;
            let pts: Vec<(f64, f64)> =
                cells.iter().map(|&(x, y)| (x as f64 + off, y as f64 + off)).collect();
            for step in trajectory_steps(&pts) {
                match step {
                    Step::Stay(p) => {
                        chart
                            .draw_series([Circle::new(p, 7, color.stroke_width(1))])
                            .map_err(text)?;
                    }
                    Step::Move { line, head } => {
                        chart
                            .draw_series([
                                PathElement::new(line.to_vec(), color.stroke_width(2)),
                                PathElement::new(head.to_vec(), color.stroke_width(2)),
                            ])
                            .map_err(text)?;
                    }
                }
            }
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 2, color.filled())))
                .map_err(text)?;
            if let (Some(&first), Some(&last)) = (pts.first(), pts.last()) {
                chart.draw_series([Circle::new(first, 5, color.filled())]).map_err(text)?;
                chart.draw_series([Cross::new(last, 6, color.stroke_width(2))]).map_err(text)?;
            }
        }
        Ok(())
    })
}

/// How [`grid_trajectories`] draws one step of a path.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    /// The agent stayed at this point: a ring.
    Stay((f64, f64)),
    /// A move: the line, shifted to the right of the direction of travel, and an arrowhead
    /// (three points, the tip in the middle) just past its midpoint.
    Move { line: [(f64, f64); 2], head: [(f64, f64); 3] },
}

/// The steps of a path in data coordinates.
fn trajectory_steps(pts: &[(f64, f64)]) -> Vec<Step> {
    pts.windows(2)
        .map(|w| {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            let (dx, dy) = (x1 - x0, y1 - y0);
            let len = (dx * dx + dy * dy).sqrt();
            if len == 0.0 {
                return Step::Stay((x0, y0));
            }
            let (ux, uy) = (dx / len, dy / len);
            let (sx, sy) = (0.08 * uy, -0.08 * ux);
            let line = [(x0 + sx, y0 + sy), (x1 + sx, y1 + sy)];
            let (mx, my) = (
                (line[0].0 + line[1].0) / 2.0 + 0.08 * ux,
                (line[0].1 + line[1].1) / 2.0 + 0.08 * uy,
            );
            let (hx, hy) = (-0.12 * ux, -0.12 * uy);
            let head = [(mx + hx - hy, my + hy + hx), (mx, my), (mx + hx + hy, my + hy - hx)];
            Step::Move { line, head }
        })
        .collect()
}

/// Sub-policy arrow maps (the paper's Figure 3): one panel per automaton-state tuple, an
/// arrow per cell for the greedy action, a dot for staying.
pub fn arrow_maps(
    path: &Path,
    size: usize,
    regions: &[Region],
    panels: &[ArrowPanel],
) -> Result<()> {
    let cols = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(cols).max(1);
    render(path, (420 * cols as u32, 420 * rows as u32), |root| {
        let areas = root.split_evenly((rows, cols));
        for (panel, area) in panels.iter().zip(&areas) {
            let mut chart = grid_panel(area, &panel.title, size, regions)?;
            for (c, &a) in panel.actions.iter().enumerate() {
                let (x, y) = ((c % size) as f64, (c / size) as f64);
                let (dx, dy) = match a {
                    1 => (-1.0, 0.0),
                    2 => (1.0, 0.0),
                    3 => (0.0, 1.0),
                    4 => (0.0, -1.0),
                    _ => (0.0, 0.0),
                };
                if (dx, dy) == (0.0, 0.0) {
                    chart.draw_series([Circle::new((x, y), 3, BLACK.filled())]).map_err(text)?;
                    continue;
                }
                let (tx, ty) = (x + 0.35 * dx, y + 0.35 * dy);
                let (bx, by) = (x - 0.3 * dx, y - 0.3 * dy);
                // the head: two strokes back from the tip, at ±45°
                let (hx, hy) = (-0.15 * dx, -0.15 * dy);
                let head = [(tx + hx - hy, ty + hy + hx), (tx, ty), (tx + hx + hy, ty + hy - hx)];
                chart
                    .draw_series([
                        PathElement::new(vec![(bx, by), (tx, ty)], BLACK.stroke_width(2)),
                        PathElement::new(head.to_vec(), BLACK.stroke_width(2)),
                    ])
                    .map_err(text)?;
            }
        }
        Ok(())
    })
}

/// Several runs' curves taken together (seeds of one setting): at each point the mean of their
/// means, and the standard deviation over all their episodes, each run counted as having as
/// many episodes as the others. Curves are cut to the shortest.
pub fn pool(label: &str, curves: &[Curve]) -> Curve {
    let len = curves.iter().map(|c| c.points.len()).min().unwrap_or(0);
    let points = (0..len)
        .map(|i| {
            let n = curves.len() as f64;
            let at = |c: &Curve| c.points[i];
            let mean = curves.iter().map(|c| at(c).length_mean).sum::<f64>() / n;
            let second =
                curves.iter().map(|c| at(c).length_std.powi(2) + at(c).length_mean.powi(2));
            let var = second.sum::<f64>() / n - mean * mean;
            let steps = curves.iter().map(|c| at(c).env_steps).sum::<f64>() / n;
            CurvePoint {
                env_steps: steps,
                length_mean: mean,
                length_std: var.max(0.0).sqrt(),
                success: curves.iter().map(|c| at(c).success).sum::<f64>() / n,
            }
        })
        .collect();
    Curve { label: label.to_string(), points }
}

/// A disc drawn under a continuous trajectory: a region or a sub-region.
#[derive(Clone, Debug, PartialEq)]
pub struct Disc {
    /// Its name (drawn at the centre; empty for none).
    pub name: String,
    /// The centre.
    pub centre: [f64; 2],
    /// The radius.
    pub radius: f64,
    /// The palette colour.
    pub color: usize,
}

/// One episode of a continuous world: its discs and the agent's positions.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanePanel {
    /// The panel's title.
    pub title: String,
    /// The regions, drawn in order (large ones first).
    pub discs: Vec<Disc>,
    /// The agent's positions, the start first.
    pub path: Vec<[f64; 2]>,
}

/// Trajectories in the plane over the square `[-extent, extent]²` (the paper's Figure 5): one
/// panel per episode, as the regions are redrawn every episode; a circle marks the start, a
/// cross the end.
pub fn plane_trajectories(path: &Path, extent: f64, panels: &[PlanePanel]) -> Result<()> {
    let cols = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(cols).max(1);
    render(path, (420 * cols as u32, 420 * rows as u32), |root| {
        let font = has_font();
        for (panel, area) in panels.iter().zip(&root.split_evenly((rows, cols))) {
            let mut builder = ChartBuilder::on(area);
            builder.margin(8);
            if font {
                builder.caption(&panel.title, (FONT, 16)).x_label_area_size(25);
                builder.y_label_area_size(35);
            }
            let mut chart =
                builder.build_cartesian_2d(-extent..extent, -extent..extent).map_err(text)?;
            let mut mesh = chart.configure_mesh();
            mesh.disable_mesh();
            if font {
                mesh.label_style((FONT, 12)).x_labels(5).y_labels(5);
            } else {
                mesh.x_labels(0).y_labels(0);
            }
            mesh.draw().map_err(text)?;
            // pixels per unit, for radii in data units
            let (x0, x1) = (chart.backend_coord(&(0.0, 0.0)).0, chart.backend_coord(&(1.0, 0.0)).0);
            let scale = f64::from(x1 - x0);
            for d in &panel.discs {
                let color = PALETTE[d.color % PALETTE.len()];
                let r = (d.radius * scale).round().max(1.0) as i32;
                let c = (d.centre[0], d.centre[1]);
                chart.draw_series([Circle::new(c, r, color.mix(0.25).filled())]).map_err(text)?;
                if font && !d.name.is_empty() {
                    let style = TextStyle::from((FONT, 12).into_font()).color(&BLACK);
                    chart.draw_series([Text::new(d.name.clone(), c, style)]).map_err(text)?;
                }
            }
            let pts: Vec<(f64, f64)> = panel.path.iter().map(|p| (p[0], p[1])).collect();
            chart.draw_series(LineSeries::new(pts.clone(), BLACK.stroke_width(2))).map_err(text)?;
            if let (Some(&first), Some(&last)) = (pts.first(), pts.last()) {
                chart.draw_series([Circle::new(first, 5, BLACK.filled())]).map_err(text)?;
                chart.draw_series([Cross::new(last, 6, RED.stroke_width(3))]).map_err(text)?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 14, row 7: a step into a cell and the step back out are drawn side by side, not
    /// over each other (the demo's optimal paths visit C and seemed to skip it).
    #[test]
    fn a_doubled_back_step_is_drawn_beside_the_step_forward() {
        let steps = trajectory_steps(&[(1.0, 5.0), (1.0, 6.0), (1.0, 5.0), (1.0, 5.0)]);
        let (Step::Move { line: up, .. }, Step::Move { line: down, .. }) = (&steps[0], &steps[1])
        else {
            panic!("two moves: {steps:?}");
        };
        // up is drawn right of x = 1, down left of it: 0.16 apart
        assert!((up[0].0 - 1.08).abs() < 1e-12 && (down[0].0 - 0.92).abs() < 1e-12, "{steps:?}");
        assert_eq!(steps[2], Step::Stay((1.0, 5.0)));
        // arrowheads point the way of travel
        let Step::Move { head, .. } = &steps[0] else { unreachable!() };
        assert!(head[1].1 > head[0].1 && head[1].1 > head[2].1, "{head:?}");
    }

    /// Issue 26, row 11: in the demo the hierarchical curve lay exactly under the flat one.
    #[test]
    fn a_curve_equal_to_an_earlier_one_is_dashed_and_named() {
        let point = |steps: f64, success: f64| CurvePoint {
            env_steps: steps,
            length_mean: 20.0,
            length_std: 1.0,
            success,
        };
        let curve = |label: &str, last: f64| Curve {
            label: label.into(),
            points: vec![point(10.0, 0.5), point(20.0, last)],
        };
        let curves = [curve("hierarchical", 1.0), curve("flat", 1.0), curve("other", 0.9)];
        assert!(twin(&curves, 0).is_none());
        assert_eq!(twin(&curves, 1).map(|c| c.label.as_str()), Some("hierarchical"));
        assert!(twin(&curves, 2).is_none(), "one point differs: drawn as itself");
    }
}
