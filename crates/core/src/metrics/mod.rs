//! Quality measures of a transferred garment, the numbers the paper argues with (§3): shape
//! (normal deviation), plausibility (penetrations), proportion (relative location), fit.
//! They take plain positions, so the method and every baseline are measured the same way.

mod fit_error;
mod folds;
mod hem;
mod intersections;
mod normal_deviation;
mod penetration;
mod relative_location;
mod report;
mod stretch;

pub use fit_error::{fit_error, FitError};
pub use folds::folded_edges;
pub use hem::{hem_spread, HemSpread};
pub use intersections::{body_edges_through, intersecting_edges, intersections};
pub use normal_deviation::{normal_deviation, triangle_deviations, NormalDeviation};
pub use penetration::{penetrating_layer_vertices, penetrating_vertices};
pub use relative_location::{relative_location_error, RelativeLocationError};
pub use report::{layer_metrics, LayerMetrics};
pub use stretch::{garment_stretch, GarmentStretch};

/// Area-weighted mean and 95th percentile of per-item values.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WeightedStats {
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
    pub count: usize,
}

impl WeightedStats {
    pub fn of(values: &[(f64, f64)]) -> WeightedStats {
        let total: f64 = values.iter().map(|v| v.1).sum();
        if values.is_empty() || total <= 0.0 {
            return WeightedStats::default();
        }
        let mean = values.iter().map(|(x, w)| x * w).sum::<f64>() / total;
        let mut sorted = values.to_vec();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut acc = 0.0;
        let mut p95 = sorted.last().map(|v| v.0).unwrap_or(0.0);
        for (x, w) in &sorted {
            acc += w;
            if acc >= 0.95 * total {
                p95 = *x;
                break;
            }
        }
        WeightedStats { mean, p95, max: sorted.last().map(|v| v.0).unwrap_or(0.0), count: values.len() }
    }
}
