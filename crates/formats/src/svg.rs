//! Sewing patterns as SVG at true scale (paper §5.5, Fig. 1 and 11).
//!
//! The document's `width`/`height` are in millimetres with a matching `viewBox`, so one
//! user unit is one millimetre on paper. Each panel is a group (`<g id=… data-panel=…>`)
//! with its sewing line, its cutting line (the sewing line offset outwards by the seam
//! allowance), a grain line arrow (the pattern's +v axis: graded panels are aligned to
//! their source panels, so the grain is kept), notches where seams end and in their
//! middle, and seam labels that match across the two panels sewn together. A 100 mm
//! scale square checks the print. Panels are laid out on shelves by their bounding boxes
//! (cutting line included), so they never overlap. Pattern space is y-up; SVG is y-down.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use glam::{DVec2, Vec2};

/// One panel to draw: its pattern (metres) and triangles (local indices).
#[derive(Clone, Debug)]
pub struct SvgPanel {
    pub name: String,
    /// The garment's split vertices in this panel (sorted); seams refer to them.
    pub vertices: Vec<u32>,
    pub triangles: Vec<[u32; 3]>,
    pub uv: Vec<Vec2>,
    /// The source panel's pattern, same vertices, for the optional overlay.
    pub source_uv: Option<Vec<Vec2>>,
}

/// One seam: panel indices and the sewn edges of each side, as the garment's split
/// vertices (the ones listed in [`SvgPanel::vertices`]).
#[derive(Clone, Debug)]
pub struct SvgSeam {
    pub label: String,
    pub panels: (usize, usize),
    pub edges: Vec<([u32; 2], [u32; 2])>,
    /// Notch positions along `edges` (k < len: the start of pair k, len: the end of the last);
    /// empty: the ends and the middle.
    pub notches: Vec<usize>,
}

#[derive(Clone, Debug)]
pub struct SvgOptions {
    /// Seam allowance, mm; 0 draws no cutting line.
    pub seam_allowance_mm: f64,
    /// Draw the source panel outlines too.
    pub source_overlay: bool,
    /// Space between panels and around the sheet, mm.
    pub margin_mm: f64,
    /// Width of a shelf row, mm (a roll of fabric or a plotter width).
    pub sheet_width_mm: f64,
}

impl Default for SvgOptions {
    fn default() -> Self {
        Self { seam_allowance_mm: 10.0, source_overlay: true, margin_mm: 20.0, sheet_width_mm: 1500.0 }
    }
}

/// A panel's layout box on the sheet, mm (for tests and callers that check overlap).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlacedBox {
    pub min: DVec2,
    pub max: DVec2,
}

/// Boundary loops of a triangle mesh (local indices), each in triangle winding order,
/// longest first.
pub fn boundary_loops(triangles: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut uses: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut next: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if uses[&(a.min(b), a.max(b))] == 1 {
                next.entry(a).or_default().push(b);
            }
        }
    }
    let mut loops = Vec::new();
    while let Some((&start, _)) = next.iter().find(|(_, v)| !v.is_empty()) {
        let mut current = start;
        let mut path = vec![start];
        loop {
            let Some(following) = next.get_mut(&current).and_then(|v| v.pop()) else { break };
            if following == start {
                break;
            }
            path.push(following);
            current = following;
            if path.len() > triangles.len() * 3 {
                break;
            }
        }
        loops.push(path);
    }
    loops.sort_by_key(|l| std::cmp::Reverse(l.len()));
    loops
}

/// The bounding box (min, max) of points; infinite (min > max) when there are none.
pub(crate) fn bounds(points: impl IntoIterator<Item = DVec2>) -> (DVec2, DVec2) {
    points.into_iter().fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.min(p), hi.max(p)))
}

fn signed_area(points: &[DVec2]) -> f64 {
    (0..points.len()).map(|i| points[i].perp_dot(points[(i + 1) % points.len()])).sum::<f64>() / 2.0
}

/// The polygon offset outwards by `distance`: miter joins at convex corners (limited to 3×
/// the distance), plain bisector offsets at reflex ones (a miter there would loop back).
pub(crate) fn offset_polygon(points: &[DVec2], distance: f64) -> Vec<DVec2> {
    let n = points.len();
    let orientation = signed_area(points).signum();
    (0..n)
        .map(|i| {
            let (prev, here, next) = (points[(i + n - 1) % n], points[i], points[(i + 1) % n]);
            // Outward normal of an edge of a counter-clockwise polygon is its direction rotated −90°.
            let normal = |a: DVec2, b: DVec2| {
                let d = (b - a).normalize_or_zero();
                DVec2::new(d.y, -d.x) * orientation
            };
            let (n1, n2) = (normal(prev, here), normal(here, next));
            let bisector = (n1 + n2).normalize_or(n1);
            let convex = (here - prev).perp_dot(next - here) * orientation >= 0.0;
            let length = if convex { distance / bisector.dot(n1).max(1.0 / 3.0) } else { distance };
            here + bisector * length
        })
        .collect()
}

/// The cutting line: the sewing line offset by the allowance, without self-crossings as
/// printed (twice: the crossing points the first pass adds are rounded by the second).
pub(crate) fn cutting_line(sewing: &[DVec2], allowance: f64) -> Vec<DVec2> {
    let once = without_self_crossings(as_printed(offset_polygon(sewing, allowance)));
    without_self_crossings(as_printed(once))
}

/// The points as the path data prints them (0.01 mm), without consecutive repeats, so the
/// crossings removed are the crossings of the printed line: a reflex corner's offset can put
/// two points within 0.01 mm, and rounding them can make a crossing that the unrounded
/// polygon does not have.
fn as_printed(points: Vec<DVec2>) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(points.len());
    for p in points {
        let p = (p * 100.0).round() / 100.0;
        if out.last().is_none_or(|&q| q.distance(p) > 0.015) {
            out.push(p);
        }
    }
    while out.len() > 1 && out[0].distance(out[out.len() - 1]) <= 0.015 {
        out.pop();
    }
    out
}

/// Where segments [a, b] and [c, d] cross (not at their ends), as the parameter on [a, b].
fn crossing(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Option<f64> {
    let (r, s) = (b - a, d - c);
    let den = r.perp_dot(s);
    if den.abs() < 1e-12 {
        return None;
    }
    let (t, u) = ((c - a).perp_dot(s) / den, (c - a).perp_dot(r) / den);
    const END: f64 = 1e-6;
    (t > END && t < 1.0 - END && u > END && u < 1.0 - END).then_some(t)
}

/// Removes the loops an offset polygon makes where it crosses itself: at a crossing of edges
/// i and j the polygon splits into [X, p_{i+1} … p_j] and the rest; the part kept is the one
/// with the larger area in the polygon's own orientation (an outward offset's spurious loops
/// at reflex corners and narrow gaps are small or turned the other way). Repeats until no
/// edges cross. Each split removes at least one vertex, and the scan resumes at edge i when
/// the rest is kept (the edges before it are unchanged and were checked), so the work stays
/// near one O(n²) pass; past a budget of segment tests the polygon is returned as it is.
fn without_self_crossings(mut points: Vec<DVec2>) -> Vec<DVec2> {
    let orientation = signed_area(&points).signum();
    let mut budget: u64 = 400_000_000;
    let mut from = 0;
    'split: while points.len() > 3 {
        let n = points.len();
        for i in from..n {
            for j in i + 2..n {
                if (j + 1) % n == i {
                    continue;
                }
                budget = budget.saturating_sub(1);
                if budget == 0 {
                    return points;
                }
                let (a, b) = (points[i], points[(i + 1) % n]);
                let Some(t) = crossing(a, b, points[j], points[(j + 1) % n]) else { continue };
                let x = a + (b - a) * t;
                let mut inner = vec![x];
                inner.extend_from_slice(&points[i + 1..=j]);
                let mut outer = points[..=i].to_vec();
                outer.push(x);
                outer.extend_from_slice(&points[j + 1..]);
                let kept = |l: &[DVec2]| if l.len() >= 3 { signed_area(l) * orientation } else { f64::NEG_INFINITY };
                if kept(&inner) > kept(&outer) {
                    points = inner;
                    from = 0;
                } else {
                    points = outer;
                    // Edges before i are as they were; i (now ending at X) is checked again.
                    from = i;
                }
                continue 'split;
            }
        }
        break;
    }
    points
}

fn path_data(points: &[DVec2]) -> String {
    let mut d = String::with_capacity(points.len() * 16);
    for (i, p) in points.iter().enumerate() {
        let _ = write!(d, "{}{:.2} {:.2}", if i == 0 { "M" } else { " L" }, p.x, p.y);
    }
    d.push_str(" Z");
    d
}

pub(crate) fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Lays out and writes the patterns; also returns each panel's box on the sheet (mm).
pub fn layout_patterns_svg(panels: &[SvgPanel], seams: &[SvgSeam], options: &SvgOptions) -> (String, Vec<PlacedBox>) {
    let allowance = options.seam_allowance_mm.max(0.0);
    let margin = options.margin_mm.max(0.0);
    // Panel outlines in mm, y flipped to SVG's down axis (before placement).
    struct Shape {
        loops: Vec<Vec<u32>>,
        sewing: Vec<Vec<DVec2>>,
        cutting: Vec<Vec<DVec2>>,
        source: Vec<Vec<DVec2>>,
        min: DVec2,
        max: DVec2,
    }
    let to_mm = |p: Vec2| DVec2::new(p.x as f64 * 1000.0, -(p.y as f64) * 1000.0);
    let shapes: Vec<Shape> = panels
        .iter()
        .map(|panel| {
            let loops = boundary_loops(&panel.triangles);
            let sewing: Vec<Vec<DVec2>> = loops.iter().map(|l| l.iter().map(|&v| to_mm(panel.uv[v as usize])).collect()).collect();
            let cutting: Vec<Vec<DVec2>> = if allowance > 0.0 { sewing.iter().take(1).map(|s| cutting_line(s, allowance)).collect() } else { Vec::new() };
            let source: Vec<Vec<DVec2>> = match (&panel.source_uv, options.source_overlay) {
                (Some(uv), true) => loops.iter().map(|l| l.iter().map(|&v| to_mm(uv[v as usize])).collect()).collect(),
                _ => Vec::new(),
            };
            let all = sewing.iter().chain(&cutting).chain(&source).flatten();
            let (min, max) = bounds(all.copied());
            let (min, max) = if min.is_finite() { (min, max) } else { (DVec2::ZERO, DVec2::ZERO) };
            Shape { loops, sewing, cutting, source, min, max }
        })
        .collect();

    // Shelf packing: tallest first, rows of at most the sheet width.
    let scale_square = 100.0;
    let mut order: Vec<usize> = (0..shapes.len()).collect();
    order.sort_by(|&a, &b| {
        let (ha, hb) = (shapes[a].max.y - shapes[a].min.y, shapes[b].max.y - shapes[b].min.y);
        hb.total_cmp(&ha).then(a.cmp(&b))
    });
    let mut offsets = vec![DVec2::ZERO; shapes.len()];
    let (mut x, mut y, mut row_height, mut width) = (margin, margin + scale_square + margin, 0.0f64, margin + scale_square + margin);
    for &i in &order {
        let size = shapes[i].max - shapes[i].min;
        if x > margin && x + size.x + margin > options.sheet_width_mm {
            x = margin;
            y += row_height + margin;
            row_height = 0.0;
        }
        offsets[i] = DVec2::new(x, y) - shapes[i].min;
        x += size.x + margin;
        row_height = row_height.max(size.y);
        width = width.max(x);
    }
    let height = y + row_height + margin;
    let boxes: Vec<PlacedBox> = shapes.iter().zip(&offsets).map(|(s, o)| PlacedBox { min: s.min + *o, max: s.max + *o }).collect();

    let mut svg = String::new();
    let _ = writeln!(svg, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.1}mm" height="{height:.1}mm" viewBox="0 0 {width:.1} {height:.1}" font-family="sans-serif">"#
    );
    let _ = writeln!(svg, "  <title>Regrade graded patterns (true scale, mm)</title>");
    let _ = writeln!(
        svg,
        r##"  <defs><marker id="grain-arrow" viewBox="0 0 10 10" refX="5" refY="5" markerWidth="6" markerHeight="6" orient="auto-start-reverse"><path d="M0 0 L10 5 L0 10 z" fill="#333"/></marker></defs>"##
    );
    let _ = writeln!(
        svg,
        r##"  <g id="scale-square"><rect x="{margin:.1}" y="{margin:.1}" width="100" height="100" fill="none" stroke="#000" stroke-width="0.5"/><text x="{:.1}" y="{:.1}" font-size="8" text-anchor="middle">100 mm</text></g>"##,
        margin + 50.0,
        margin + 54.0
    );

    // Which side of which seam runs along each panel, for labels and notches.
    let local_index = |panel: usize, vertex: u32| panels[panel].vertices.binary_search(&vertex).ok();
    for (index, (shape, offset)) in shapes.iter().zip(&offsets).enumerate() {
        let place = |p: &DVec2| *p + *offset;
        let _ = writeln!(svg, r#"  <g id="panel-{index}" data-panel="{}">"#, escape(&panels[index].name));
        for loop_points in &shape.source {
            let placed: Vec<DVec2> = loop_points.iter().map(place).collect();
            let _ = writeln!(svg, r##"    <path class="source-line" d="{}" fill="none" stroke="#2a7fd4" stroke-width="0.4" stroke-dasharray="3 2"/>"##, path_data(&placed));
        }
        for loop_points in &shape.cutting {
            let placed: Vec<DVec2> = loop_points.iter().map(place).collect();
            let _ = writeln!(svg, r##"    <path class="cutting-line" d="{}" fill="none" stroke="#000" stroke-width="0.5"/>"##, path_data(&placed));
        }
        for loop_points in &shape.sewing {
            let placed: Vec<DVec2> = loop_points.iter().map(place).collect();
            let _ = writeln!(svg, r##"    <path class="sewing-line" d="{}" fill="#f4efe6" fill-opacity="0.6" stroke="#c0392b" stroke-width="0.4" stroke-dasharray="4 1.5"/>"##, path_data(&placed));
        }
        // Grain line: vertical through the centre, 60 % of the panel's height.
        let (lo, hi) = (shape.min + *offset, shape.max + *offset);
        let centre = (lo + hi) / 2.0;
        let half = (hi.y - lo.y) * 0.3;
        let _ = writeln!(
            svg,
            r##"    <line class="grain-line" x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#333" stroke-width="0.5" marker-start="url(#grain-arrow)" marker-end="url(#grain-arrow)"/>"##,
            centre.x, centre.y - half, centre.x, centre.y + half
        );
        let _ = writeln!(
            svg,
            r#"    <text class="panel-name" x="{:.2}" y="{:.2}" font-size="7" text-anchor="middle" transform="rotate(-90 {:.2} {:.2})">{}</text>"#,
            centre.x - 3.0,
            centre.y,
            centre.x - 3.0,
            centre.y,
            escape(&panels[index].name)
        );
        // Seam sides on this panel: notches where the seam puts them (its ends, and inside it
        // where its two sides meet), the label by the middle.
        for seam in seams {
            let sides: Vec<Vec<[u32; 2]>> = [(seam.panels.0, 0), (seam.panels.1, 1)]
                .iter()
                .filter(|(p, _)| *p == index)
                .map(|&(_, side)| seam.edges.iter().map(|e| if side == 0 { e.0 } else { e.1 }).collect())
                .collect();
            for edges in sides {
                let points: Vec<DVec2> = edges
                    .iter()
                    .flat_map(|e| e.iter())
                    .filter_map(|&v| local_index(index, v))
                    .map(|l| place(&to_mm(panels[index].uv[l])))
                    .collect();
                if points.len() < 2 {
                    continue;
                }
                let mut notches: Vec<DVec2> = if seam.notches.is_empty() || points.len() != 2 * edges.len() {
                    vec![points[0], points[points.len() - 1], points[points.len() / 2]]
                } else {
                    seam.notches.iter().filter_map(|&k| points.get(if k < edges.len() { 2 * k } else { 2 * edges.len() - 1 }).copied()).collect()
                };
                notches.dedup_by(|a, b| a.distance(*b) < 1e-6);
                for notch in &notches {
                    let inward = (centre - *notch).normalize_or(DVec2::Y);
                    let (a, b) = (*notch - inward * allowance.max(4.0) * 0.6, *notch + inward * 3.0);
                    let _ = writeln!(
                        svg,
                        r##"    <line class="notch" data-seam="{}" x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#000" stroke-width="0.6"/>"##,
                        escape(&seam.label),
                        a.x,
                        a.y,
                        b.x,
                        b.y
                    );
                }
                let mid = points[points.len() / 2];
                let label_at = mid + (centre - mid).normalize_or(DVec2::Y) * 8.0;
                let _ = writeln!(
                    svg,
                    r##"    <text class="seam-label" x="{:.2}" y="{:.2}" font-size="6" text-anchor="middle" fill="#c0392b">{}</text>"##,
                    label_at.x,
                    label_at.y,
                    escape(&seam.label)
                );
            }
        }
        let _ = writeln!(svg, "  </g>");
        let _ = shape.loops.len();
    }
    let _ = writeln!(svg, "</svg>");
    (svg, boxes)
}

/// Writes the patterns as one SVG document (see the module docs).
pub fn write_patterns_svg(panels: &[SvgPanel], seams: &[SvgSeam], options: &SvgOptions) -> String {
    layout_patterns_svg(panels, seams, options).0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(size: f32, at: Vec2) -> SvgPanel {
        SvgPanel {
            name: format!("square {size}"),
            vertices: vec![0, 1, 2, 3],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            uv: vec![at, at + Vec2::new(size, 0.0), at + Vec2::new(size, size), at + Vec2::new(0.0, size)],
            source_uv: None,
        }
    }

    fn self_crossings(p: &[DVec2]) -> usize {
        let n = p.len();
        (0..n).flat_map(|i| (i + 2..n).map(move |j| (i, j))).filter(|&(i, j)| (j + 1) % n != i && crossing(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]).is_some()).count()
    }

    /// A comb (narrow slots between teeth, short edges at sharp reflex corners): the
    /// per-vertex offset crosses itself there; the cutting line must not, and must still
    /// enclose the sewing line at the allowance along the outer edges.
    #[test]
    fn the_cutting_line_of_a_comb_does_not_cross_itself() {
        let mut comb = vec![DVec2::new(0.0, 0.0), DVec2::new(100.0, 0.0)];
        for k in (0..5).rev() {
            let x = 20.0 * k as f64;
            comb.extend([DVec2::new(x + 12.0, 60.0), DVec2::new(x + 10.0, 60.0), DVec2::new(x + 10.0, 20.0), DVec2::new(x + 8.0, 20.0)]);
        }
        comb.retain(|p| p.x <= 100.0);
        let offset = offset_polygon(&comb, 10.0);
        assert!(self_crossings(&offset) > 0, "the raw offset was expected to cross itself");
        let cutting = without_self_crossings(offset);
        assert_eq!(self_crossings(&cutting), 0, "{cutting:?}");
        assert!(signed_area(&cutting).abs() > signed_area(&comb).abs());
        // The outer edges' offsets are kept: 10 below the bottom, 10 above the teeth.
        let (low, high) = cutting.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.y), h.max(p.y)));
        assert!((low + 10.0).abs() < 1e-9 && (high - 70.0).abs() < 1e-9, "{low} {high}");
    }

    /// Two offset points 0.0003 mm apart at a reflex corner: the unrounded line is simple,
    /// but printed at 0.01 mm the two points split apart onto the neighbouring edge and the
    /// line crosses itself. The cutting line is cleaned as printed.
    #[test]
    fn the_printed_cutting_line_does_not_cross_itself() {
        let line = [(300.0, 250.0), (300.0, 303.32), (239.52, 303.32), (234.2349, 303.3901), (234.2351, 303.3899), (232.24, 295.15), (232.24, 250.0)]
            .map(|(x, y)| DVec2::new(x, y))
            .to_vec();
        let printed = |p: &[DVec2]| p.iter().map(|q| (*q * 100.0).round() / 100.0).collect::<Vec<_>>();
        assert_eq!(self_crossings(&line), 0);
        assert_eq!(self_crossings(&printed(&without_self_crossings(line.clone()))), 1, "the case the cleaning must handle");
        let cleaned = without_self_crossings(as_printed(line.clone()));
        assert_eq!(self_crossings(&printed(&cleaned)), 0, "{cleaned:?}");
        assert_eq!(cleaned.len(), line.len() - 1, "only the repeated point goes");
    }

    /// A thousand teeth (4002 outline points, a loop at every slot): one pass, no crossing.
    #[test]
    fn a_long_comb_is_cleaned_in_one_pass() {
        let teeth = 1000;
        let width = 20.0 * teeth as f64;
        let mut comb = vec![DVec2::new(0.0, 0.0), DVec2::new(width, 0.0)];
        for k in (0..teeth).rev() {
            let x = 20.0 * k as f64;
            comb.extend([DVec2::new(x + 12.0, 60.0), DVec2::new(x + 10.0, 60.0), DVec2::new(x + 10.0, 20.0), DVec2::new(x + 8.0, 20.0)]);
        }
        comb.retain(|p| p.x <= width);
        let started = std::time::Instant::now();
        let cutting = without_self_crossings(offset_polygon(&comb, 10.0));
        let seconds = started.elapsed().as_secs_f64();
        assert_eq!(self_crossings(&cutting), 0);
        assert!(seconds < 20.0, "{seconds} s for {} points", comb.len());
    }

    #[test]
    fn boundary_loop_of_a_quad_is_its_four_corners() {
        let loops = boundary_loops(&[[0, 1, 2], [0, 2, 3]]);
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 4);
    }

    #[test]
    fn panels_do_not_overlap_and_units_are_millimetres() {
        let panels: Vec<SvgPanel> = (0..7).map(|i| square(0.2 + 0.05 * i as f32, Vec2::ZERO)).collect();
        let (svg, boxes) = layout_patterns_svg(&panels, &[], &SvgOptions::default());
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                let (a, b) = (boxes[i], boxes[j]);
                let apart = a.max.x <= b.min.x || b.max.x <= a.min.x || a.max.y <= b.min.y || b.max.y <= a.min.y;
                assert!(apart, "{a:?} overlaps {b:?}");
            }
        }
        // A 0.2 m square with a 10 mm allowance is 220 mm wide on paper.
        // (f32 patterns: 0.2 m is 200.000003 mm.)
        assert!(boxes.iter().any(|b| ((b.max.x - b.min.x) - 220.0).abs() < 1e-3), "{boxes:?}");
        assert!(svg.contains("mm\" height=") && svg.contains("viewBox=\"0 0 "));
        assert_eq!(svg.matches("class=\"sewing-line\"").count(), 7);
        assert_eq!(svg.matches("class=\"grain-line\"").count(), 7);
    }
}
