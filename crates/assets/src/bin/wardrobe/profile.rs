//! The radius of a skirt-like layer row by row: the body's convex section plus a piecewise
//! linear ease above `flare_from` (tight at waistbands and bodices, easing towards the
//! hips); below it the radius only grows, by at least `flare_slope` per metre of drop
//! (A-line and flared skirts hang straight from the widest point over the hull of both
//! legs, so every horizontal section is a scaled cone section: close to developable).
//! Optional: an inner layer to clear by `gap` (layers, §5.4) and ruffles, waves
//! a·(1 + cos kθ)/2 whose amplitude grows quadratically towards the hem.

use crate::body::Body;
use crate::error::WardrobeError;
use crate::tube::{axis_center, body_radius, heights, Tube};

#[derive(Clone, Debug)]
pub struct Ruffle {
    pub amplitude: f64,
    /// Extra flare (radius per metre of drop) below `from`: the ruffle's fullness.
    pub flare: f64,
    pub waves: usize,
    pub from: f64,
}

#[derive(Clone, Debug)]
pub struct Profile {
    /// Heights where rows must exist (top, seams, hem), top to bottom.
    pub breaks: Vec<f64>,
    pub step: f64,
    pub columns: usize,
    /// (height, ease) points above `flare_from`, top to bottom.
    pub ease: Vec<(f64, f64)>,
    pub flare_from: f64,
    pub flare_slope: f64,
    pub ruffle: Option<Ruffle>,
    pub clearance: f64,
}

fn ease_at(points: &[(f64, f64)], y: f64) -> f64 {
    let Some(first) = points.first() else { return 0.0 };
    if y >= first.0 {
        return first.1;
    }
    for w in points.windows(2) {
        let ((y0, e0), (y1, e1)) = (w[0], w[1]);
        if y <= y0 && y >= y1 {
            let s = if y0 > y1 { (y0 - y) / (y0 - y1) } else { 0.0 };
            return e0 + (e1 - e0) * s;
        }
    }
    points.last().map_or(0.0, |p| p.1)
}

/// Radius of `tube` at height y and column j (linear between rows; `None` outside).
pub fn radius_at(tube: &Tube, y: f64, column: usize) -> Option<f64> {
    let h = &tube.heights;
    for i in 0..h.len().saturating_sub(1) {
        if y <= h[i] + 1e-9 && y >= h[i + 1] - 1e-9 {
            let s = if h[i] > h[i + 1] { (h[i] - y) / (h[i] - h[i + 1]) } else { 0.0 };
            return Some(tube.radius[i][column] + (tube.radius[i + 1][column] - tube.radius[i][column]) * s.clamp(0.0, 1.0));
        }
    }
    None
}

/// Builds the tube; returns it with the row index of every break height.
pub fn build(body: &Body, profile: &Profile, inner: Option<(&Tube, f64)>, garment: &str) -> Result<(Tube, Vec<usize>), WardrobeError> {
    let fail = |reason: &str| WardrobeError::Design { garment: garment.into(), reason: reason.into() };
    let mut rows = vec![*profile.breaks.first().ok_or_else(|| fail("no heights"))?];
    let mut break_rows = vec![0];
    for w in profile.breaks.windows(2) {
        rows.extend(heights(w[0], w[1], profile.step).into_iter().skip(1));
        break_rows.push(rows.len() - 1);
    }
    let center = match inner {
        Some((t, _)) => t.center,
        None => axis_center(body, &rows),
    };
    let n = profile.columns;
    let base = body_radius(body, center, &rows, n).ok_or_else(|| fail("a body section does not contain the axis"))?;
    let mut radius = vec![vec![0.0; n]; rows.len()];
    for i in 0..rows.len() {
        let y = rows[i];
        for j in 0..n {
            radius[i][j] = if y >= profile.flare_from || i == 0 {
                base[i][j] + ease_at(&profile.ease, y)
            } else {
                let floor = base[i][j] + ease_at(&profile.ease, profile.flare_from);
                floor.max(radius[i - 1][j] + profile.flare_slope * (rows[i - 1] - y))
            };
            if let Some((inner, gap)) = inner {
                if let Some(r) = radius_at(inner, y, j) {
                    radius[i][j] = radius[i][j].max(r + gap);
                }
            }
        }
    }
    // Ruffles on top of the finished profile (adding them above would accumulate them
    // through the monotone flare rule).
    for i in 0..rows.len() {
        let y = rows[i];
        for j in 0..n {
            if let Some(ruffle) = &profile.ruffle {
                if y < ruffle.from {
                    let hem = rows[rows.len() - 1];
                    let s = ((ruffle.from - y) / (ruffle.from - hem).max(1e-9)).clamp(0.0, 1.0);
                    let theta = std::f64::consts::TAU * j as f64 / n as f64;
                    radius[i][j] += ruffle.flare * (ruffle.from - y) + ruffle.amplitude * s * 0.5 * (1.0 + (ruffle.waves as f64 * theta).cos());
                }
            }
        }
    }
    let mut tube = Tube { center, columns: n, heights: rows, radius };
    tube.symmetrise();
    tube.push_out(body, profile.clearance);
    if let Some((inner, gap)) = inner {
        // Keep clear of the inner layer after the push (it can only have grown the outer).
        for i in 0..tube.heights.len() {
            for j in 0..n {
                if let Some(r) = radius_at(inner, tube.heights[i], j) {
                    tube.radius[i][j] = tube.radius[i][j].max(r + gap);
                }
            }
        }
    }
    Ok((tube, break_rows))
}
