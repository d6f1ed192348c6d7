//! A size run for the pattern room: every size of each piece as a graded nest, in SVG at true
//! scale and in the DXF-AAMA / ASTM D6673 layout, with its `.RUL` grade-rule table.
//!
//! The DXF is ASCII release 12 (`AC1009`), millimetres. One BLOCK per piece and size
//! (`PIECE_SIZE`), all of a piece's sizes INSERTed so that their grain-line midpoints meet
//! (the nest). Block coordinates are the size's pattern as graded (`TEXCOORD_0`, mm, y up).
//! Inside each block, on the AAMA layers:
//! - 1: the cut line (the sew line offset outwards by the seam allowance), closed POLYLINE,
//!   and the Piece System Text (`Piece Name:`, `Size:`, `Quantity:`, `Material:`);
//! - 14: the sew line (the panel's outline), closed POLYLINE;
//! - 2 / 3: a POINT on every sew-line point: turn points (where the source outline turns by
//!   more than 25°) on 2, curve points on 3;
//! - 4: notches as POINTs on the cut line, group 30 (z) the depth and 50 the angle (degrees
//!   counter-clockwise from +x) pointing into the piece: point + depth·(cos, sin) is the
//!   sew-line point notched;
//! - 7: the grain line, vertical through the middle of the sew line's bounds, 60 % of its
//!   height; its midpoint is the piece's grading reference;
//! - 15: annotation text (the seam labels, as on the SVG);
//! - 5 (base size only): a grade reference line (along +x through the grain midpoint) and a
//!   grade rule number `# n` at every sew-line point.
//!
//! The Style System Text (`Style Name:`, `Creation Date:`, `Creation Time:`, `Author:`,
//! `Sample Size:`, `Grade Rule Table:`, `Units: METRIC`) is on layer 1 below the pieces.
//!
//! The `.RUL` gives each rule's growth from the sample (base) size in every size, x then y in
//! mm with 2 decimals, four sizes to a line, measured with the sizes aligned at their grain
//! midpoints: base point + growth = that size's point. Equal growths share one rule.
//! Sources: FashionCraft's `docs/dxf-aama-astm.md` and `docs/grading.md` (their summary of
//! S. Bakker, *ePattern ASTM Standard*, 2011–12, and the Grafis export notes).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use glam::DVec2;

use crate::svg::{bounds, cutting_line, escape, offset_polygon};

/// One piece in every size: the same outline points in each.
#[derive(Clone, Debug)]
pub struct SizedPiece {
    pub name: String,
    /// The sew line per size (mm, y up, the pattern's own frame), one point per outline
    /// vertex, the same vertices in every size.
    pub outlines: Vec<Vec<DVec2>>,
    /// Turn points (corners) of the outline; the other points are curve points.
    pub corners: Vec<bool>,
    /// Per size, the outline points that carry a notch.
    pub notches: Vec<Vec<usize>>,
    /// Seam labels per size: (outline point by the label, label).
    pub labels: Vec<Vec<(usize, String)>>,
    pub quantity: u32,
    pub material: String,
}

/// A garment graded to a series of sizes.
#[derive(Clone, Debug)]
pub struct SizeRun {
    pub style: String,
    pub sizes: Vec<String>,
    /// The sample size (the source's): rules are growths from it.
    pub base: usize,
    pub pieces: Vec<SizedPiece>,
    pub seam_allowance_mm: f64,
    /// `dd-mm-yyyy` and `hh:mm`, UTC.
    pub date: String,
    pub time: String,
}

/// 7-bit ASCII: accents dropped from the common Latin letters, other characters `?`.
pub fn ascii(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            c if c.is_ascii() && !c.is_ascii_control() => c,
            'à' | 'á' | 'â' | 'ä' | 'ã' | 'å' => 'a',
            'è' | 'é' | 'ê' | 'ë' => 'e',
            'ì' | 'í' | 'î' | 'ï' => 'i',
            'ò' | 'ó' | 'ô' | 'ö' | 'õ' => 'o',
            'ù' | 'ú' | 'û' | 'ü' => 'u',
            'ñ' => 'n',
            'ç' => 'c',
            '→' => '>',
            _ => '?',
        })
        .collect()
}

/// A block name: upper-case letters, digits, `_` and `-`.
pub fn block_name(piece: &str, size: &str) -> String {
    let part = |s: &str| -> String {
        let s: String = ascii(s).to_ascii_uppercase().chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
        s.split('_').filter(|p| !p.is_empty()).collect::<Vec<_>>().join("_")
    };
    format!("{}_{}", part(piece), part(size))
}

/// The grain-line midpoint of an outline: the middle of its bounds.
pub fn grain_midpoint(outline: &[DVec2]) -> DVec2 {
    let (lo, hi) = bounds(outline.iter().copied());
    (lo + hi) / 2.0
}

/// Growth of every outline point of every piece in every size from the base, mm, with the
/// sizes aligned at their grain midpoints: `[piece][point][size]`.
pub fn growths(run: &SizeRun) -> Vec<Vec<Vec<DVec2>>> {
    run.pieces
        .iter()
        .map(|piece| {
            let mids: Vec<DVec2> = piece.outlines.iter().map(|o| grain_midpoint(o)).collect();
            let base = &piece.outlines[run.base];
            (0..base.len())
                .map(|i| piece.outlines.iter().zip(&mids).map(|(o, m)| (o[i] - *m) - (base[i] - mids[run.base])).collect())
                .collect()
        })
        .collect()
}

/// One grade rule: a growth (x, y mm) per size.
pub type Rule = Vec<(f64, f64)>;

/// The rule numbers of every outline point (`[piece][point]`, from 1) and the rules in order
/// (growths rounded to the table's 0.01 mm; equal rounded growths share a rule).
pub fn grade_rules(run: &SizeRun) -> (Vec<Vec<usize>>, Vec<Rule>) {
    let round = |x: f64| (x * 100.0).round() / 100.0 + 0.0;
    let mut index: BTreeMap<Vec<(i64, i64)>, usize> = BTreeMap::new();
    let mut rules = Vec::new();
    let numbers = growths(run)
        .into_iter()
        .map(|piece| {
            piece
                .into_iter()
                .map(|sizes| {
                    let rounded: Vec<(f64, f64)> = sizes.iter().map(|g| (round(g.x), round(g.y))).collect();
                    let key: Vec<(i64, i64)> = rounded.iter().map(|&(x, y)| ((x * 100.0).round() as i64, (y * 100.0).round() as i64)).collect();
                    *index.entry(key).or_insert_with(|| {
                        rules.push(rounded);
                        rules.len()
                    })
                })
                .collect()
        })
        .collect();
    (numbers, rules)
}

/// The `.RUL` grade-rule table.
pub fn rul(run: &SizeRun) -> String {
    let (_, rules) = grade_rules(run);
    let mut out = String::new();
    let size_list: Vec<String> = run.sizes.iter().map(|s| ascii(s).replace(' ', "_")).collect();
    let _ = writeln!(out, "AUTHOR: Regrade;Regrade;{}", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(out, "CREATION DATE: {}", run.date);
    let _ = writeln!(out, "CREATION TIME: {}", run.time);
    let _ = writeln!(out, "UNITS: METRIC");
    let _ = writeln!(out, "GRADE RULE TABLE: {}", table_name(run));
    let _ = writeln!(out, "NUMBER OF SIZES: {}", run.sizes.len());
    let _ = writeln!(out, "SIZE LIST: {}", size_list.join(" "));
    let _ = writeln!(out, "SAMPLE SIZE: {}", size_list[run.base]);
    for (n, rule) in rules.iter().enumerate() {
        let _ = writeln!(out, "RULE: DELTA {}", n + 1);
        for line in rule.chunks(4) {
            let pairs: Vec<String> = line.iter().map(|(x, y)| format!("{x:.2}, {y:.2}")).collect();
            let _ = writeln!(out, "{}", pairs.join(" "));
        }
    }
    let _ = writeln!(out, "END");
    out
}

fn table_name(run: &SizeRun) -> String {
    block_name(&run.style, "").trim_end_matches('_').to_owned()
}

/// DXF group-code writer.
struct Dxf(String);

impl Dxf {
    fn pair(&mut self, code: u16, value: impl std::fmt::Display) {
        let _ = write!(self.0, "{code:>3}\n{value}\n");
    }
    fn num(&mut self, code: u16, value: f64) {
        self.pair(code, format!("{:.3}", value + 0.0));
    }
    fn point(&mut self, code: u16, p: DVec2, z: f64) {
        self.num(code, p.x);
        self.num(code + 10, p.y);
        self.num(code + 20, z);
    }
    fn polyline(&mut self, layer: u16, points: &[DVec2]) {
        self.pair(0, "POLYLINE");
        self.pair(8, layer);
        self.pair(66, 1);
        self.pair(70, 1);
        self.point(10, DVec2::ZERO, 0.0);
        for p in points {
            self.pair(0, "VERTEX");
            self.pair(8, layer);
            self.point(10, *p, 0.0);
        }
        self.pair(0, "SEQEND");
        self.pair(8, layer);
    }
    fn text(&mut self, layer: u16, at: DVec2, height: f64, text: &str) {
        self.pair(0, "TEXT");
        self.pair(8, layer);
        self.point(10, at, 0.0);
        self.num(40, height);
        self.pair(1, ascii(text));
    }
    fn line(&mut self, layer: u16, a: DVec2, b: DVec2) {
        self.pair(0, "LINE");
        self.pair(8, layer);
        self.point(10, a, 0.0);
        self.point(11, b, 0.0);
    }
}

/// The layers of the file and their colours.
const LAYERS: [(u16, u16); 9] = [(1, 7), (2, 3), (3, 4), (4, 1), (5, 6), (7, 5), (8, 2), (14, 1), (15, 8)];

/// The graded nest as DXF-AAMA (see the module docs).
pub fn aama_dxf(run: &SizeRun) -> String {
    let mut d = Dxf(String::new());
    d.pair(0, "SECTION");
    d.pair(2, "HEADER");
    d.pair(9, "$ACADVER");
    d.pair(1, "AC1009");
    d.pair(9, "$INSUNITS");
    d.pair(70, 4);
    d.pair(9, "$MEASUREMENT");
    d.pair(70, 1);
    d.pair(0, "ENDSEC");
    d.pair(0, "SECTION");
    d.pair(2, "TABLES");
    d.pair(0, "TABLE");
    d.pair(2, "LTYPE");
    d.pair(70, 1);
    d.pair(0, "LTYPE");
    d.pair(2, "CONTINUOUS");
    d.pair(70, 0);
    d.pair(3, "Solid line");
    d.pair(72, 65);
    d.pair(73, 0);
    d.num(40, 0.0);
    d.pair(0, "ENDTAB");
    d.pair(0, "TABLE");
    d.pair(2, "LAYER");
    d.pair(70, LAYERS.len());
    for (layer, colour) in LAYERS {
        d.pair(0, "LAYER");
        d.pair(2, layer);
        d.pair(70, 0);
        d.pair(62, colour);
        d.pair(6, "CONTINUOUS");
    }
    d.pair(0, "ENDTAB");
    d.pair(0, "ENDSEC");

    let (numbers, _) = grade_rules(run);
    let allowance = run.seam_allowance_mm.max(0.0);
    d.pair(0, "SECTION");
    d.pair(2, "BLOCKS");
    for (p, piece) in run.pieces.iter().enumerate() {
        for (s, size) in run.sizes.iter().enumerate() {
            let sew = &piece.outlines[s];
            let name = block_name(&piece.name, size);
            d.pair(0, "BLOCK");
            d.pair(8, 0);
            d.pair(2, &name);
            d.pair(70, 0);
            d.point(10, DVec2::ZERO, 0.0);
            d.pair(3, &name);
            if allowance > 0.0 {
                d.polyline(1, &cutting_line(sew, allowance));
            }
            d.polyline(14, sew);
            for (i, q) in sew.iter().enumerate() {
                d.pair(0, "POINT");
                d.pair(8, if piece.corners[i] { 2 } else { 3 });
                d.point(10, *q, 0.0);
            }
            // Notches on the cut line, pointing in to the sew-line point they mark.
            let offset = if allowance > 0.0 { offset_polygon(sew, allowance) } else { sew.clone() };
            for &i in &piece.notches[s] {
                let (at, to) = (offset[i], sew[i]);
                let depth = at.distance(to);
                let angle = if depth > 0.0 { (to - at).to_angle().to_degrees() } else { 0.0 };
                d.pair(0, "POINT");
                d.pair(8, 4);
                d.point(10, at, depth);
                d.num(50, angle);
            }
            let (lo, hi) = bounds(sew.iter().copied());
            let mid = (lo + hi) / 2.0;
            let half = (hi.y - lo.y) * 0.3;
            d.line(7, mid - DVec2::new(0.0, half), mid + DVec2::new(0.0, half));
            let text_at = |k: f64| mid + DVec2::new(6.0, half * 0.5 - k * 8.0);
            d.text(1, text_at(0.0), 5.0, &format!("Piece Name: {}", piece.name));
            d.text(1, text_at(1.0), 5.0, &format!("Size: {size}"));
            d.text(1, text_at(2.0), 5.0, &format!("Quantity: {}", piece.quantity));
            d.text(1, text_at(3.0), 5.0, &format!("Material: {}", piece.material));
            for (i, label) in &piece.labels[s] {
                let towards = (mid - sew[*i]).normalize_or(DVec2::Y);
                d.text(15, sew[*i] + towards * 8.0, 3.5, label);
            }
            if s == run.base {
                d.line(5, mid, mid + DVec2::new((hi.x - lo.x) * 0.3, 0.0));
                for (i, q) in sew.iter().enumerate() {
                    d.text(5, *q, 2.0, &format!("# {}", numbers[p][i]));
                }
            }
            d.pair(0, "ENDBLK");
            d.pair(8, 0);
        }
    }
    d.pair(0, "ENDSEC");

    // The nest: each piece's sizes inserted with their grain midpoints at one point, pieces
    // in a row.
    d.pair(0, "SECTION");
    d.pair(2, "ENTITIES");
    let mut x = 0.0;
    let margin = 50.0 + 2.0 * allowance;
    let mut bottom: f64 = 0.0;
    for piece in &run.pieces {
        let mids: Vec<DVec2> = piece.outlines.iter().map(|o| grain_midpoint(o)).collect();
        let (lo, hi) = bounds(piece.outlines.iter().zip(&mids).flat_map(|(o, m)| o.iter().map(move |q| *q - *m)));
        let at = DVec2::new(x - lo.x + margin / 2.0, 0.0);
        bottom = bottom.min(lo.y);
        for (s, size) in run.sizes.iter().enumerate() {
            d.pair(0, "INSERT");
            d.pair(8, 1);
            d.pair(2, block_name(&piece.name, size));
            d.point(10, at - mids[s], 0.0);
        }
        x += hi.x - lo.x + margin;
    }
    let style_at = |k: f64| DVec2::new(0.0, bottom - margin - k * 8.0);
    let lines = [
        format!("Style Name: {}", run.style),
        format!("Creation Date: {}", run.date),
        format!("Creation Time: {}", run.time),
        format!("Author: Regrade;Regrade;{}", env!("CARGO_PKG_VERSION")),
        format!("Sample Size: {}", run.sizes[run.base]),
        format!("Grade Rule Table: {}", table_name(run)),
        "Units: METRIC".to_owned(),
    ];
    for (k, line) in lines.iter().enumerate() {
        d.text(1, style_at(k as f64), 5.0, line);
    }
    d.pair(0, "ENDSEC");
    d.pair(0, "EOF");
    d.0
}

/// One colour per size, from blue (smallest) to orange (largest).
fn size_colour(index: usize, count: usize) -> String {
    let t = if count > 1 { index as f64 / (count - 1) as f64 } else { 0.0 };
    let (a, b) = ([40.0, 90.0, 200.0], [230.0, 120.0, 20.0]);
    let c: Vec<u8> = (0..3).map(|k| (a[k] + (b[k] - a[k]) * t) as u8).collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The graded nest as SVG at true scale (mm): each piece's sizes overlaid at their grain
/// midpoints, one colour per size (the base thicker), a legend and a 100 mm square.
pub fn nest_svg(run: &SizeRun) -> String {
    let margin = 30.0;
    let mut boxes = Vec::new();
    for piece in &run.pieces {
        let mids: Vec<DVec2> = piece.outlines.iter().map(|o| grain_midpoint(o)).collect();
        let (lo, hi) = bounds(piece.outlines.iter().zip(&mids).flat_map(|(o, m)| o.iter().map(move |q| DVec2::new(q.x - m.x, m.y - q.y))));
        boxes.push((lo, hi, mids));
    }
    // Shelves of at most 2 m.
    let legend = 20.0 + 12.0 * run.sizes.len() as f64;
    let (mut x, mut y, mut row, mut width) = (margin, margin + 100.0 + legend + margin, 0.0f64, 0.0f64);
    let mut origins = Vec::new();
    for (lo, hi, _) in &boxes {
        let size = *hi - *lo;
        if x > margin && x + size.x + margin > 2000.0 {
            x = margin;
            y += row + margin;
            row = 0.0;
        }
        origins.push(DVec2::new(x, y) - *lo);
        x += size.x + margin;
        row = row.max(size.y);
        width = width.max(x);
    }
    let width = width.max(margin + 300.0);
    let height = y + row + margin;
    let mut svg = String::new();
    let _ = writeln!(svg, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(svg, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.1}mm" height="{height:.1}mm" viewBox="0 0 {width:.1} {height:.1}" font-family="sans-serif">"#);
    let _ = writeln!(svg, "  <title>Regrade graded nest: {} (true scale, mm)</title>", escape(&run.style));
    let _ = writeln!(svg, r##"  <rect x="{margin}" y="{margin}" width="100" height="100" fill="none" stroke="#000" stroke-width="0.5"/><text x="{:.1}" y="{:.1}" font-size="8" text-anchor="middle">100 mm</text>"##, margin + 50.0, margin + 54.0);
    for (s, size) in run.sizes.iter().enumerate() {
        let ly = margin + 100.0 + 16.0 + 12.0 * s as f64;
        let base = if s == run.base { " (base)" } else { "" };
        let _ = writeln!(svg, r#"  <line x1="{margin}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{}" stroke-width="2"/><text class="size-legend" x="{:.1}" y="{:.1}" font-size="8">{}{base}</text>"#, margin + 20.0, size_colour(s, run.sizes.len()), margin + 25.0, ly + 3.0, escape(size));
    }
    for ((piece, (_, _, mids)), origin) in run.pieces.iter().zip(&boxes).zip(&origins) {
        let _ = writeln!(svg, r#"  <g class="nest-piece" data-piece="{}">"#, escape(&piece.name));
        for (s, outline) in piece.outlines.iter().enumerate() {
            let m = mids[s];
            let mut d = String::new();
            for (i, q) in outline.iter().enumerate() {
                let _ = write!(d, "{}{:.2} {:.2}", if i == 0 { "M" } else { " L" }, origin.x + q.x - m.x, origin.y + m.y - q.y);
            }
            let stroke = if s == run.base { 0.8 } else { 0.4 };
            let _ = writeln!(svg, r#"    <path class="size" data-size="{}" d="{d} Z" fill="none" stroke="{}" stroke-width="{stroke}"/>"#, escape(&run.sizes[s]), size_colour(s, run.sizes.len()));
        }
        let half = piece.outlines[run.base].iter().map(|q| (q.y - mids[run.base].y).abs()).fold(0.0, f64::max) * 0.6;
        let _ = writeln!(svg, r##"    <line class="grain-line" x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#333" stroke-width="0.5"/>"##, origin.x, origin.y - half, origin.x, origin.y + half);
        let _ = writeln!(svg, r#"    <text x="{:.2}" y="{:.2}" font-size="7" transform="rotate(-90 {:.2} {:.2})">{}</text>"#, origin.x - 3.0, origin.y, origin.x - 3.0, origin.y, escape(&piece.name));
        let _ = writeln!(svg, "  </g>");
    }
    let _ = writeln!(svg, "</svg>");
    svg
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_run() -> SizeRun {
        let square = |s: f64, at: DVec2| vec![at, at + DVec2::new(s, 0.0), at + DVec2::new(s, s), at + DVec2::new(0.0, s)];
        SizeRun {
            style: "Test dress".into(),
            sizes: vec!["S".into(), "M".into(), "L".into()],
            base: 1,
            pieces: vec![SizedPiece {
                name: "Front: é".into(),
                outlines: vec![square(90.0, DVec2::new(5.0, 5.0)), square(100.0, DVec2::ZERO), square(110.0, DVec2::new(-20.0, 3.0))],
                corners: vec![true; 4],
                notches: vec![vec![0], vec![0, 2], vec![1]],
                labels: vec![vec![(1, "A1".into())]; 3],
                quantity: 1,
                material: "fabric".into(),
            }],
            seam_allowance_mm: 10.0,
            date: "21-12-2026".into(),
            time: "04:00".into(),
        }
    }

    #[test]
    fn base_plus_growth_is_each_size_aligned_at_the_grain_midpoint() {
        let run = square_run();
        let g = growths(&run);
        let piece = &run.pieces[0];
        for s in 0..3 {
            for i in 0..4 {
                let expected = piece.outlines[s][i] - grain_midpoint(&piece.outlines[s]);
                let got = piece.outlines[1][i] - grain_midpoint(&piece.outlines[1]) + g[0][i][s];
                assert!(expected.distance(got) < 1e-9);
            }
        }
        assert_eq!(g[0][0][1], DVec2::ZERO, "the base grows by nothing");
        // The square grows by ±5 mm in S and L at each corner: four distinct rules.
        let (numbers, rules) = grade_rules(&run);
        assert_eq!(numbers[0], [1, 2, 3, 4]);
        assert_eq!(rules[0], [(5.0, 5.0), (0.0, 0.0), (-5.0, -5.0)]);
        let table = rul(&run);
        assert!(table.contains("SIZE LIST: S M L\nSAMPLE SIZE: M\n"), "{table}");
        assert!(table.contains("RULE: DELTA 1\n5.00, 5.00 0.00, 0.00 -5.00, -5.00\n"), "{table}");
        assert!(table.ends_with("END\n"));
    }

    #[test]
    fn the_dxf_has_a_block_per_piece_and_size_on_the_aama_layers() {
        let dxf = aama_dxf(&square_run());
        assert!(dxf.is_ascii());
        for name in ["FRONT_E_S", "FRONT_E_M", "FRONT_E_L"] {
            assert_eq!(dxf.matches(&format!("\n  2\n{name}\n")).count(), 2, "{name}: its BLOCK and its INSERT");
        }
        assert!(dxf.contains("Piece Name: Front: e"));
        // Notches: 1 + 2 + 1, on layer 4; rule numbers only in the base size.
        assert_eq!(dxf.matches("  0\nPOINT\n  8\n4\n").count(), 4);
        assert_eq!(dxf.matches("\n# ").count(), 4);
        assert!(dxf.ends_with("  0\nEOF\n"));
    }
}
