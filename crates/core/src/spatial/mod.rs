//! Spatial queries over triangle meshes: a BVH, closest points, segment intersections and
//! generalized winding numbers. All in f64, unit-agnostic (the transfer works in cm).

mod bvh;
mod closest_point;
mod segment;
mod winding;

pub use bvh::{Bvh, BvhNode};
pub use closest_point::{closest_point_on_triangle, ClosestPoint};
pub use segment::{segment_triangle, SegmentHit};
pub use winding::triangle_solid_angle;
