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

fn signed_area(points: &[DVec2]) -> f64 {
    (0..points.len()).map(|i| points[i].perp_dot(points[(i + 1) % points.len()])).sum::<f64>() / 2.0
}

/// Miter joins longer than this many allowances are clipped (a bevel at that distance).
const MITER_LIMIT: f64 = 2.0;

/// The raw offset of a polygon (Clipper's construction): every edge moved outwards by
/// `distance`; convex corners joined by a miter, clipped at `MITER_LIMIT`; reflex corners
/// joined through the corner itself, which makes a small backwards loop that
/// [`outer_boundary`] removes. Counter-clockwise in, counter-clockwise out.
fn raw_offset(points: &[DVec2], distance: f64) -> Vec<DVec2> {
    let n = points.len();
    // Outward normal of an edge of a counter-clockwise polygon: its direction rotated −90°.
    let normal = |a: DVec2, b: DVec2| {
        let d = (b - a).normalize_or_zero();
        DVec2::new(d.y, -d.x)
    };
    let mut out = Vec::with_capacity(2 * n);
    for i in 0..n {
        let (prev, here, next) = (points[(i + n - 1) % n], points[i], points[(i + 1) % n]);
        let (n1, n2) = (normal(prev, here), normal(here, next));
        let turn = (here - prev).perp_dot(next - here);
        let cos = n1.dot(n2).clamp(-1.0, 1.0);
        if turn < 0.0 && cos < 1.0 - 1e-12 {
            out.extend([here + n1 * distance, here, here + n2 * distance]);
            continue;
        }
        // At a full reversal the bisector is the incoming direction.
        let bisector = (n1 + n2).normalize_or((here - prev).normalize_or(n1));
        // The miter point is at distance / cos(θ/2) along the bisector, θ the turn angle.
        let half_cos = ((1.0 + cos) / 2.0).sqrt();
        if half_cos * MITER_LIMIT >= 1.0 {
            out.push(here + bisector * (distance / half_cos));
        } else {
            // Clipped: a bevel across the bisector at MITER_LIMIT × distance, from the first
            // offset edge's line ((x − here)·n₁ = distance) to the second's.
            let (tip, across) = (here + bisector * (distance * MITER_LIMIT), bisector.perp());
            let reach = distance * (1.0 - MITER_LIMIT * half_cos);
            out.extend([tip + across * (reach / across.dot(n1)), tip + across * (reach / across.dot(n2))]);
        }
    }
    out
}

/// Where segments p0→p1 and q0→q1 cross: parameters (s, t) along each, both in [0, 1].
fn segment_crossing(p0: DVec2, p1: DVec2, q0: DVec2, q1: DVec2) -> Option<(f64, f64)> {
    let (r, d) = (p1 - p0, q1 - q0);
    let denominator = r.perp_dot(d);
    if denominator.abs() < 1e-18 * (r.length_squared() * d.length_squared()).sqrt().max(1e-300) {
        return None;
    }
    let w = q0 - p0;
    let (s, t) = (w.perp_dot(d) / denominator, w.perp_dot(r) / denominator);
    ((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t)).then_some((s, t))
}

/// Winding number of a closed curve around `p`.
fn winding_number(curve: &[DVec2], p: DVec2) -> i32 {
    let mut winding = 0;
    for i in 0..curve.len() {
        let (a, b) = (curve[i], curve[(i + 1) % curve.len()]);
        let side = (b - a).perp_dot(p - a);
        if a.y <= p.y && b.y > p.y && side > 0.0 {
            winding += 1;
        } else if a.y > p.y && b.y <= p.y && side < 0.0 {
            winding -= 1;
        }
    }
    winding
}

/// The outer boundary of the region a closed curve winds around positively (Clipper's
/// "positive" fill rule, outer contour only). Every segment is split where another crosses
/// it or ends on it; a piece is on the boundary when the winding number just to its left is
/// positive and just to its right is zero; the pieces are chained head to tail and the
/// largest loop is kept. Backwards loops of reflex corners and zigzags of short edges lie
/// inside and disappear; collinear overlaps and touching vertices need no special case.
fn outer_boundary(curve: &[DVec2]) -> Vec<DVec2> {
    let n = curve.len();
    if n < 3 {
        return curve.to_vec();
    }
    let (lo, hi) = curve.iter().fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    let tolerance = 1e-9 * (hi - lo).max_element().max(1e-12);
    let segment = |i: usize| (curve[i], curve[(i + 1) % n]);
    // Split points of every segment, as (parameter, point); a crossing's point is computed
    // once and shared by both segments so the pieces chain exactly.
    let mut splits: Vec<Vec<(f64, DVec2)>> = (0..n).map(|i| vec![(0.0, curve[i]), (1.0, curve[(i + 1) % n])]).collect();
    for i in 0..n {
        let (p0, p1) = segment(i);
        let length_squared = (p1 - p0).length_squared();
        if length_squared <= 0.0 {
            continue;
        }
        for j in 0..n {
            if j == i {
                continue;
            }
            let (q0, q1) = segment(j);
            // The other segment's start on this one (ends are the next segment's starts).
            let s = (q0 - p0).dot(p1 - p0) / length_squared;
            if s > 0.0 && s < 1.0 && (p0 + (p1 - p0) * s).distance(q0) <= tolerance {
                splits[i].push((s, q0));
            }
            if j > i {
                if let Some((s, t)) = segment_crossing(p0, p1, q0, q1) {
                    let point = p0 + (p1 - p0) * s;
                    splits[i].push((s, point));
                    splits[j].push((t, point));
                }
            }
        }
    }
    let mut pieces: Vec<(DVec2, DVec2)> = Vec::new();
    for list in &mut splits {
        list.sort_by(|a, b| a.0.total_cmp(&b.0));
        for pair in list.windows(2) {
            let (a, b) = (pair[0].1, pair[1].1);
            let length = a.distance(b);
            if length <= tolerance {
                continue;
            }
            let (middle, left) = ((a + b) / 2.0, (b - a).perp() / length * (10.0 * tolerance).max(length * 1e-6).min(length * 0.1));
            if winding_number(curve, middle + left) > 0 && winding_number(curve, middle - left) == 0 {
                pieces.push((a, b));
            }
        }
    }
    // Chain head to tail, starting at the lowest-leftmost piece (on the outer loop).
    let mut used = vec![false; pieces.len()];
    let mut best: Vec<DVec2> = Vec::new();
    while let Some(first) = (0..pieces.len()).filter(|&k| !used[k]).min_by(|&a, &b| {
        let (p, q) = (pieces[a].0, pieces[b].0);
        p.y.total_cmp(&q.y).then(p.x.total_cmp(&q.x))
    }) {
        let mut chain = vec![pieces[first].0];
        used[first] = true;
        let mut at = pieces[first].1;
        while at.distance(chain[0]) > tolerance {
            let Some(next) = (0..pieces.len()).filter(|&k| !used[k]).min_by(|&a, &b| pieces[a].0.distance(at).total_cmp(&pieces[b].0.distance(at))) else { break };
            if pieces[next].0.distance(at) > 1e3 * tolerance {
                break;
            }
            used[next] = true;
            chain.push(pieces[next].0);
            at = pieces[next].1;
        }
        if chain.len() >= 3 && signed_area(&chain) > signed_area(&best) {
            best = chain;
        }
    }
    best
}

/// The polygon offset outwards by `distance` without self-crossings: the outer boundary of
/// its raw offset (mitred convex corners clipped at `MITER_LIMIT`, reflex corners and
/// concave stretches cleaned up). Any orientation in; the result has the input's.
fn offset_polygon(points: &[DVec2], distance: f64) -> Vec<DVec2> {
    let counter_clockwise = signed_area(points) >= 0.0;
    let mut ccw: Vec<DVec2> = points.to_vec();
    if !counter_clockwise {
        ccw.reverse();
    }
    ccw.dedup_by(|a, b| a.distance(*b) < 1e-9);
    while ccw.len() > 3 && ccw[0].distance(ccw[ccw.len() - 1]) < 1e-9 {
        ccw.pop();
    }
    let mut result = outer_boundary(&raw_offset(&ccw, distance));
    if !counter_clockwise {
        result.reverse();
    }
    result
}

fn path_data(points: &[DVec2]) -> String {
    let mut d = String::with_capacity(points.len() * 16);
    for (i, p) in points.iter().enumerate() {
        let _ = write!(d, "{}{:.2} {:.2}", if i == 0 { "M" } else { " L" }, p.x, p.y);
    }
    d.push_str(" Z");
    d
}

fn escape(text: &str) -> String {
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
            let cutting: Vec<Vec<DVec2>> = if allowance > 0.0 { sewing.iter().take(1).map(|s| offset_polygon(s, allowance)).collect() } else { Vec::new() };
            let source: Vec<Vec<DVec2>> = match (&panel.source_uv, options.source_overlay) {
                (Some(uv), true) => loops.iter().map(|l| l.iter().map(|&v| to_mm(uv[v as usize])).collect()).collect(),
                _ => Vec::new(),
            };
            let all = sewing.iter().chain(&cutting).chain(&source).flatten();
            let (min, max) = all.fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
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
        // Seam sides on this panel: notches at the ends and the middle, the label by the middle.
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
                let mut notches = vec![points[0], points[points.len() - 1], points[points.len() / 2]];
                notches.dedup_by(|a, b| a.distance(*b) < 1e-6);
                for notch in &notches {
                    let inward = (centre - *notch).normalize_or(DVec2::Y);
                    let (a, b) = (*notch - inward * allowance.max(4.0) * 0.6, *notch + inward * 3.0);
                    let _ = writeln!(svg, r##"    <line class="notch" x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#000" stroke-width="0.6"/>"##, a.x, a.y, b.x, b.y);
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

    fn self_crossings(polygon: &[DVec2]) -> usize {
        let n = polygon.len();
        let mut count = 0;
        for i in 0..n {
            for j in i + 2..n {
                if (j + 1) % n == i {
                    continue;
                }
                let crossing = segment_crossing(polygon[i], polygon[(i + 1) % n], polygon[j], polygon[(j + 1) % n]);
                count += usize::from(crossing.is_some_and(|(s, t)| s > 1e-9 && s < 1.0 - 1e-9 && t > 1e-9 && t < 1.0 - 1e-9));
            }
        }
        count
    }

    fn distance_to_polygon(p: DVec2, polygon: &[DVec2]) -> f64 {
        (0..polygon.len())
            .map(|i| {
                let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
                let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                p.distance(a + (b - a) * t)
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn inside(p: DVec2, polygon: &[DVec2]) -> bool {
        let mut inside = false;
        for i in 0..polygon.len() {
            let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                inside = !inside;
            }
        }
        inside
    }

    /// The cutting line is simple, keeps the allowance from the sewing line everywhere (at
    /// most √(limit² + 1) allowances at a clipped miter's ends) and encloses it.
    fn check_offset(polygon: &[DVec2], distance: f64) {
        let offset = offset_polygon(polygon, distance);
        assert_eq!(self_crossings(&offset), 0, "the cutting line crosses itself: {offset:?}");
        for p in &offset {
            let d = distance_to_polygon(*p, polygon);
            assert!(d > distance * (1.0 - 1e-6) && d < distance * (MITER_LIMIT.hypot(1.0) + 1e-6), "cutting point {p} at {d} from the sewing line");
        }
        // Every point of the sewing line (and the middle of every edge) is inside, at least the allowance away.
        for i in 0..polygon.len() {
            for p in [polygon[i], (polygon[i] + polygon[(i + 1) % polygon.len()]) / 2.0] {
                assert!(inside(p, &offset), "{p} is outside the cutting line");
                assert!(distance_to_polygon(p, &offset) > distance * (1.0 - 1e-6));
            }
        }
        assert_eq!(signed_area(&offset) > 0.0, signed_area(polygon) > 0.0);
    }

    #[test]
    fn offset_of_concave_and_spiky_outlines_is_simple() {
        // An L shape (one reflex corner), clockwise too.
        let l_shape = [(0.0, 0.0), (100.0, 0.0), (100.0, 40.0), (40.0, 40.0), (40.0, 120.0), (0.0, 120.0)].map(|(x, y)| DVec2::new(x, y));
        check_offset(&l_shape, 10.0);
        check_offset(&l_shape.iter().rev().copied().collect::<Vec<_>>(), 10.0);
        // A comb: notches narrower than twice the allowance fill in, sharp teeth are clipped.
        let mut comb = vec![DVec2::new(0.0, 0.0), DVec2::new(100.0, 0.0)];
        for k in (0..5).rev() {
            let x = 20.0 * k as f64;
            comb.extend([DVec2::new(x + 20.0, 60.0), DVec2::new(x + 12.0, 60.0), DVec2::new(x + 10.0, 20.0), DVec2::new(x + 8.0, 60.0)]);
        }
        comb.push(DVec2::new(0.0, 60.0));
        check_offset(&comb, 10.0);
        // A densely sampled wavy circle with kinks: per-vertex offsets would zigzag.
        let wavy: Vec<DVec2> = (0..400)
            .map(|i| {
                let a = i as f64 / 400.0 * std::f64::consts::TAU;
                let r = 150.0 + 6.0 * (a * 23.0).sin() + if i % 50 == 0 { -8.0 } else { 0.0 };
                DVec2::new(r * a.cos(), r * a.sin())
            })
            .collect();
        check_offset(&wavy, 10.0);
        // A thin spike (a turn of almost 180°) is clipped, not a long miter.
        let spike = [(0.0, 0.0), (100.0, 0.0), (100.0, 50.0), (50.0, 52.0), (-200.0, 51.0), (50.0, 50.5), (0.0, 50.0)].map(|(x, y)| DVec2::new(x, y));
        check_offset(&spike, 10.0);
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
