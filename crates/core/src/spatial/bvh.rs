//! Bounding volume hierarchy over the triangles of a mesh.
//!
//! A binary tree of axis-aligned boxes built by median split of triangle centroids along
//! the longest axis (O(n log n)), leaves of at most [`LEAF_SIZE`] triangles. Each node also
//! stores the first-order (dipole) data of the fast generalized winding number of Barill et
//! al. 2018: the sum of its triangles' area vectors and their area-weighted centroid.
//!
//! Notation: `triangles[order[first..first+count]]` are a leaf's triangles; `area_vector` =
//! Σ ½ (b−a)×(c−a); `center` = area-weighted centroid; `radius` = max distance from `center`
//! to the node's box.

use glam::DVec3;

/// Maximum triangles per leaf.
pub const LEAF_SIZE: usize = 4;

#[derive(Clone, Debug)]
pub struct BvhNode {
    pub min: DVec3,
    pub max: DVec3,
    /// Leaf: index of the first triangle in `order`; inner: index of the left child (the
    /// right child is `left + 1`).
    pub first_or_left: u32,
    /// Triangles in a leaf, 0 for an inner node.
    pub count: u32,
    pub area_vector: DVec3,
    pub center: DVec3,
    pub radius: f64,
}

/// A BVH that owns a copy of its mesh (positions in f64).
#[derive(Clone, Debug)]
pub struct Bvh {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    pub nodes: Vec<BvhNode>,
    /// Triangle indices in leaf order.
    pub order: Vec<u32>,
}

impl Bvh {
    /// The tree of a mesh's triangles (its `f32` positions widened).
    pub fn of_mesh(mesh: &crate::mesh::TriMesh) -> Bvh {
        Bvh::new(mesh.positions.iter().map(|p| p.as_dvec3()).collect(), mesh.triangles.clone())
    }

    /// Builds the tree. Triangles with an out-of-range index are skipped (callers validate).
    pub fn new(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Bvh {
        let n = positions.len() as u32;
        let mut order: Vec<u32> = (0..triangles.len() as u32)
            .filter(|&t| triangles[t as usize].iter().all(|&i| i < n))
            .collect();
        let centroids: Vec<DVec3> = triangles
            .iter()
            .map(|t| {
                if t.iter().all(|&i| i < n) {
                    (positions[t[0] as usize] + positions[t[1] as usize] + positions[t[2] as usize]) / 3.0
                } else {
                    DVec3::ZERO
                }
            })
            .collect();
        let mut bvh = Bvh { positions, triangles, nodes: Vec::new(), order: Vec::new() };
        if order.is_empty() {
            bvh.nodes.push(BvhNode {
                min: DVec3::INFINITY,
                max: DVec3::NEG_INFINITY,
                first_or_left: 0,
                count: 0,
                area_vector: DVec3::ZERO,
                center: DVec3::ZERO,
                radius: 0.0,
            });
            return bvh;
        }
        let len = order.len();
        bvh.nodes.reserve(2 * len / LEAF_SIZE + 2);
        bvh.nodes.push(bvh.empty_node());
        bvh.build(0, &mut order, 0, len, &centroids);
        bvh.order = order;
        bvh
    }

    fn empty_node(&self) -> BvhNode {
        BvhNode {
            min: DVec3::INFINITY,
            max: DVec3::NEG_INFINITY,
            first_or_left: 0,
            count: 0,
            area_vector: DVec3::ZERO,
            center: DVec3::ZERO,
            radius: 0.0,
        }
    }

    fn build(&mut self, node: usize, order: &mut [u32], start: usize, end: usize, centroids: &[DVec3]) {
        let (mut min, mut max) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        let (mut cmin, mut cmax) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        let mut area_vector = DVec3::ZERO;
        let mut weighted = DVec3::ZERO;
        let mut area_sum = 0.0;
        for &t in &order[start..end] {
            let [a, b, c] = self.corners(t as usize);
            min = min.min(a).min(b).min(c);
            max = max.max(a).max(b).max(c);
            let cen = centroids[t as usize];
            cmin = cmin.min(cen);
            cmax = cmax.max(cen);
            let av = 0.5 * (b - a).cross(c - a);
            let area = av.length();
            area_vector += av;
            weighted += area * cen;
            area_sum += area;
        }
        let center = if area_sum > 0.0 { weighted / area_sum } else { 0.5 * (min + max) };
        let radius = (0..8)
            .map(|k| {
                let corner = DVec3::new(
                    if k & 1 == 0 { min.x } else { max.x },
                    if k & 2 == 0 { min.y } else { max.y },
                    if k & 4 == 0 { min.z } else { max.z },
                );
                corner.distance(center)
            })
            .fold(0.0, f64::max);
        {
            let n = &mut self.nodes[node];
            n.min = min;
            n.max = max;
            n.area_vector = area_vector;
            n.center = center;
            n.radius = radius;
        }
        let count = end - start;
        let extent = cmax - cmin;
        if count <= LEAF_SIZE || extent.max_element() <= 0.0 {
            let n = &mut self.nodes[node];
            n.first_or_left = start as u32;
            n.count = count as u32;
            return;
        }
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = start + count / 2;
        order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
        });
        let left = self.nodes.len();
        self.nodes.push(self.empty_node());
        self.nodes.push(self.empty_node());
        self.nodes[node].first_or_left = left as u32;
        self.nodes[node].count = 0;
        self.build(left, order, start, mid, centroids);
        self.build(left + 1, order, mid, end, centroids);
    }

    /// Corner positions of triangle `t`.
    #[inline]
    pub fn corners(&self, t: usize) -> [DVec3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.positions[a as usize], self.positions[b as usize], self.positions[c as usize]]
    }

    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Squared distance from `p` to a node's box (0 inside).
    #[inline]
    pub(crate) fn box_distance_squared(node: &BvhNode, p: DVec3) -> f64 {
        let d = (node.min - p).max(DVec3::ZERO).max(p - node.max);
        d.length_squared()
    }

    /// Whether segment `a + s·d`, s ∈ [0, 1], meets a node's box (slab test, padded).
    #[inline]
    pub(crate) fn segment_meets_box(node: &BvhNode, a: DVec3, inv_d: DVec3, pad: f64) -> bool {
        let lo = node.min - DVec3::splat(pad);
        let hi = node.max + DVec3::splat(pad);
        let t1 = (lo - a) * inv_d;
        let t2 = (hi - a) * inv_d;
        let tmin = t1.min(t2);
        let tmax = t1.max(t2);
        // NaN (0 · ∞ on a slab boundary) is treated as "no constraint" by max/min ordering.
        let enter = tmin.x.max(tmin.y).max(tmin.z).max(0.0);
        let exit = tmax.x.min(tmax.y).min(tmax.z).min(1.0);
        enter <= exit
    }
}
