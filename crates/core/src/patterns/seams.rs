//! Seams between panels and their lengths on each side.
//!
//! A panel boundary edge whose welded endpoints are also the endpoints of another panel
//! boundary edge is sewn to it; edges with no partner are garment boundaries (hems,
//! necklines). Sewn edge pairs between the same two panels that chain through shared
//! welded vertices form one seam. Two sides of a seam are sewn together, so their pattern
//! lengths must agree: `mismatch` measures by how much they do not.

use std::collections::BTreeMap;

use glam::DVec2;

/// One seam: where panel `panels.0` is sewn to panel `panels.1` (possibly the same panel).
#[derive(Clone, Debug, PartialEq)]
pub struct Seam {
    pub id: usize,
    pub panels: (usize, usize),
    /// The split-vertex edges of each side, pair by pair, in order along the seam when they
    /// form one chain (see [`Seam::drift`]).
    pub edges: Vec<([u32; 2], [u32; 2])>,
    /// Pattern length of each side, metres.
    pub lengths: (f64, f64),
    /// |lengths.0 − lengths.1|, metres.
    pub mismatch: f64,
    /// The largest difference of the two sides' lengths from the seam's start to any of its
    /// vertices, metres: how far a point of one side is from its partner when the two are
    /// pinned together at the start (≥ `mismatch`; measured along the seam when its edges form
    /// one chain, else as `mismatch`).
    pub drift: f64,
    /// Where the notches go: positions along `edges` (k < len: the start of pair k; len: the
    /// end of the last pair). The two ends, and inside the seam about every
    /// [`NOTCH_SPACING`] a vertex where the two sides' lengths from the start agree within
    /// [`NOTCH_AGREEMENT`] (see [`notch_positions`]).
    pub notches: Vec<usize>,
}

/// Notches inside a seam are placed about this far apart (metres), at least one in the middle.
pub const NOTCH_SPACING: f64 = 0.2;
/// A notch marks a point where the two sides must meet: their lengths from the seam's start
/// agree there within this (metres).
pub const NOTCH_AGREEMENT: f64 = 0.0005;

/// Notch positions along one seam whose side lengths from the start are `a` and `b` at each of
/// its vertices (both start at 0): the ends, and for each of the ⌈L / spacing⌉ − 1 (at least
/// one) evenly spaced targets the nearest vertex within half a spacing where |a − b| ≤
/// `agreement`. A target with no such vertex gets no notch.
pub fn notch_positions(a: &[f64], b: &[f64], spacing: f64, agreement: f64) -> Vec<usize> {
    let n = a.len();
    if n < 2 {
        return (0..n).collect();
    }
    let total = a[n - 1];
    let count = ((total / spacing).ceil() as usize).max(2);
    let mut notches = vec![0];
    for j in 1..count {
        let target = total * j as f64 / count as f64;
        let reach = 0.5 * total / count as f64;
        let best = (1..n - 1)
            .filter(|&k| (a[k] - target).abs() <= reach && (a[k] - b[k]).abs() <= agreement)
            .min_by(|&k, &l| (a[k] - target).abs().total_cmp(&(a[l] - target).abs()));
        if let Some(k) = best {
            if notches.last() != Some(&k) {
                notches.push(k);
            }
        }
    }
    notches.push(n - 1);
    notches
}

/// Boundary edges of a split mesh, each as (a, b) in triangle order.
pub fn boundary_edges(triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut count: BTreeMap<(u32, u32), (u32, [u32; 2])> = BTreeMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let entry = count.entry((a.min(b), a.max(b))).or_insert((0, [a, b]));
            entry.0 += 1;
        }
    }
    count.into_values().filter(|(n, _)| *n == 1).map(|(_, e)| e).collect()
}

/// A panel's boundary cut into runs whose pattern lengths the flattening holds (instead of
/// every edge's): `edges` are the panel's [`boundary_edges`], `welded` gives a local
/// vertex's welded vertex, `partner` the panel an edge is sewn to (`None` on a hem) and
/// `length` an edge's 3D length. A run ends where the partner changes and where the boundary
/// turns back on itself (the tip of a dart or a cone cut open: the two sides of one seam),
/// and a run longer than `max_length` is cut into equal pieces. The pieces are placed along
/// the welded chain, so the two sides of a seam are cut at the same welded vertices and each
/// piece has the same length on both. `max_length` ≤ 0, or a boundary that is not a set of
/// simple loops, gives every edge its own run.
pub fn boundary_runs(
    edges: &[[u32; 2]],
    welded: impl Fn(u32) -> u32,
    partner: impl Fn([u32; 2]) -> Option<u32>,
    length: impl Fn([u32; 2]) -> f64,
    max_length: f64,
) -> Vec<Vec<[u32; 2]>> {
    let singletons = || edges.iter().map(|&e| vec![e]).collect();
    if !(max_length > 0.0) {
        return singletons();
    }
    let mut outgoing: BTreeMap<u32, usize> = BTreeMap::new();
    for (k, e) in edges.iter().enumerate() {
        if outgoing.insert(e[0], k).is_some() {
            return singletons();
        }
    }
    if edges.iter().any(|e| !outgoing.contains_key(&e[1])) {
        return singletons();
    }
    let mut visited = vec![false; edges.len()];
    let mut runs = Vec::new();
    for first in 0..edges.len() {
        if visited[first] {
            continue;
        }
        let mut cycle = Vec::new();
        let mut k = first;
        while !visited[k] {
            visited[k] = true;
            cycle.push(edges[k]);
            k = outgoing[&edges[k][1]];
        }
        let m = cycle.len();
        // Vertex cycle[i][0] lies between edges i − 1 and i.
        let breaks: Vec<usize> = (0..m)
            .filter(|&i| {
                let (before, after) = (cycle[(i + m - 1) % m], cycle[i]);
                partner(before) != partner(after) || welded(before[0]) == welded(after[1])
            })
            .collect();
        let mut pieces: Vec<Vec<[u32; 2]>> = Vec::new();
        if breaks.is_empty() {
            // One closed run: start it at its smallest welded vertex.
            let start = (0..m).min_by_key(|&i| welded(cycle[i][0])).unwrap_or(0);
            pieces.push((0..m).map(|i| cycle[(start + i) % m]).collect());
        } else {
            for (b, &start) in breaks.iter().enumerate() {
                let end = breaks.get(b + 1).copied().unwrap_or(breaks[0] + m);
                pieces.push((start..end).map(|i| cycle[i % m]).collect());
            }
        }
        for run in pieces {
            runs.extend(cut_run(run, &welded, &length, max_length));
        }
    }
    runs
}

/// Cuts one run into ⌈total / max_length⌉ pieces of near-equal 3D length: an edge goes to the
/// piece its midpoint falls in. That rule gives the same cut walked either way (up to exact
/// ties); walking from the run's smaller welded end (closed runs: towards the smaller welded
/// neighbour of the start) makes the two sides of a seam sum their lengths in the same order,
/// so they are cut alike to the bit.
fn cut_run(run: Vec<[u32; 2]>, welded: &impl Fn(u32) -> u32, length: &impl Fn([u32; 2]) -> f64, max_length: f64) -> Vec<Vec<[u32; 2]>> {
    let n = run.len();
    let (head, tail) = (welded(run[0][0]), welded(run[n - 1][1]));
    let reversed = if head == tail { n > 1 && welded(run[0][1]) > welded(run[n - 1][0]) } else { head > tail };
    let order: Vec<usize> = if reversed { (0..n).rev().collect() } else { (0..n).collect() };
    let lengths: Vec<f64> = order.iter().map(|&k| length(run[k])).collect();
    let total: f64 = lengths.iter().sum();
    let count = (total / max_length).ceil().max(1.0) as usize;
    let mut piece_of = vec![0usize; n];
    let mut walked = 0.0;
    for (position, &k) in order.iter().enumerate() {
        let middle = walked + 0.5 * lengths[position];
        piece_of[k] = ((middle / total * count as f64) as usize).min(count - 1);
        walked += lengths[position];
    }
    let mut pieces = vec![Vec::new(); count];
    for (k, e) in run.into_iter().enumerate() {
        pieces[piece_of[k]].push(e);
    }
    pieces.retain(|p| !p.is_empty());
    pieces
}

/// The seams of a split mesh, given the panel of every split vertex and the weld map.
pub fn seam_lengths(triangles: &[[u32; 3]], panel_of_vertex: &[u32], weld: &[u32], uv: &[DVec2]) -> Vec<Seam> {
    let boundary = boundary_edges(triangles);
    let mut by_welded: BTreeMap<(u32, u32), Vec<[u32; 2]>> = BTreeMap::new();
    for e in &boundary {
        let (a, b) = (weld[e[0] as usize], weld[e[1] as usize]);
        by_welded.entry((a.min(b), a.max(b))).or_default().push(*e);
    }
    // Sewn pairs, the second side oriented like the first (same welded start vertex).
    let mut pairs: Vec<([u32; 2], [u32; 2])> = Vec::new();
    for sides in by_welded.values() {
        if let [first, second] = sides[..] {
            let second = if weld[second[0] as usize] == weld[first[0] as usize] { second } else { [second[1], second[0]] };
            let (p, q) = (panel_of_vertex[first[0] as usize], panel_of_vertex[second[0] as usize]);
            pairs.push(if (p, first) <= (q, second) { (first, second) } else { (second, first) });
        }
    }
    // Chain pairs between the same two panels through shared welded vertices (union-find).
    let mut parent: Vec<usize> = (0..pairs.len()).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let mut at_vertex: BTreeMap<(u32, u32, u32), usize> = BTreeMap::new();
    for (i, (first, second)) in pairs.iter().enumerate() {
        let key_panels = (panel_of_vertex[first[0] as usize], panel_of_vertex[second[0] as usize]);
        for v in [first[0], first[1]] {
            match at_vertex.get(&(key_panels.0, key_panels.1, weld[v as usize])) {
                Some(&j) => {
                    let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                    parent[a.max(b)] = a.min(b);
                }
                None => {
                    at_vertex.insert((key_panels.0, key_panels.1, weld[v as usize]), i);
                }
            }
        }
    }
    let mut groups: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for i in 0..pairs.len() {
        groups.entry(find(&mut parent, i)).or_default().push(i);
    }
    let length = |e: [u32; 2]| uv[e[0] as usize].distance(uv[e[1] as usize]);
    groups
        .into_values()
        .enumerate()
        .map(|(id, members)| {
            let edges = along_the_seam(members.iter().map(|&i| pairs[i]).collect(), weld);
            let (mut lengths, mut drift) = ((0.0, 0.0), 0.0f64);
            let (mut walked_a, mut walked_b) = (vec![0.0], vec![0.0]);
            for (e, f) in &edges {
                lengths = (lengths.0 + length(*e), lengths.1 + length(*f));
                drift = drift.max((lengths.0 - lengths.1).abs());
                walked_a.push(lengths.0);
                walked_b.push(lengths.1);
            }
            let notches = notch_positions(&walked_a, &walked_b, NOTCH_SPACING, NOTCH_AGREEMENT);
            let (first, second) = edges[0];
            Seam {
                id,
                panels: (panel_of_vertex[first[0] as usize] as usize, panel_of_vertex[second[0] as usize] as usize),
                edges,
                lengths,
                mismatch: (lengths.0 - lengths.1).abs(),
                drift,
                notches,
            }
        })
        .collect()
}

/// One seam's edge pairs in order along it, each oriented along the walk, starting at an end
/// of the chain (a closed seam: at its smallest welded vertex); as given when the pairs do
/// not form one simple chain.
fn along_the_seam(pairs: Vec<([u32; 2], [u32; 2])>, weld: &[u32]) -> Vec<([u32; 2], [u32; 2])> {
    let w = |v: u32| weld[v as usize];
    let mut at: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (k, (e, _)) in pairs.iter().enumerate() {
        at.entry(w(e[0])).or_default().push(k);
        at.entry(w(e[1])).or_default().push(k);
    }
    if at.values().any(|l| l.len() > 2) {
        return pairs;
    }
    let Some(mut current) = at.iter().find(|(_, l)| l.len() == 1).or_else(|| at.iter().next()).map(|(v, _)| *v) else {
        return pairs;
    };
    let mut used = vec![false; pairs.len()];
    let mut chain = Vec::with_capacity(pairs.len());
    while let Some(&k) = at[&current].iter().find(|&&k| !used[k]) {
        used[k] = true;
        let (e, f) = pairs[k];
        let (e, f) = if w(e[0]) == current { (e, f) } else { ([e[1], e[0]], [f[1], f[0]]) };
        chain.push((e, f));
        current = w(e[1]);
    }
    if chain.len() == pairs.len() { chain } else { pairs }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use super::*;

    /// A closed boundary loop through local vertices 0, 1, … count − 1.
    fn loop_edges(count: usize) -> Vec<[u32; 2]> {
        (0..count as u32).map(|k| [k, (k + 1) % count as u32]).collect()
    }

    /// 3D length of a welded edge: uneven along the seam (welded 100…110), so that pieces are
    /// cut by length, not by count.
    fn seam_length(a: u32, b: u32) -> f64 {
        let k = a.min(b) as f64;
        if a.abs_diff(b) == 1 && k < 120.0 { 0.03 + 0.004 * (k - 100.0).powi(2) } else { 0.3 }
    }

    /// The runs of one panel whose boundary loop goes through the welded vertices `welded`
    /// (local vertex k is welded[k]; edge k → k + 1 is sewn to `partner[k]`), each as its set
    /// of welded edges.
    fn runs(welded: &[u32], partner: &[Option<u32>], max_length: f64) -> Vec<BTreeSet<(u32, u32)>> {
        let edges = loop_edges(welded.len());
        let w = |v: u32| welded[v as usize];
        let partner_of = |e: [u32; 2]| partner[e[0] as usize];
        let length = |e: [u32; 2]| seam_length(w(e[0]), w(e[1]));
        boundary_runs(&edges, w, partner_of, length, max_length)
            .into_iter()
            .map(|run| run.iter().map(|e| (w(e[0]).min(w(e[1])), w(e[0]).max(w(e[1])))).collect())
            .collect()
    }

    #[test]
    fn runs_end_where_the_partner_changes() {
        // A quad panel: seam to panel 1 (3 edges), hem, seam to panel 2 (2 edges), hem.
        let welded = [100, 101, 102, 103, 200, 300, 301, 400];
        let partner = [Some(1), Some(1), Some(1), None, Some(2), Some(2), None, None];
        let r = runs(&welded, &partner, 10.0);
        assert_eq!(r.len(), 4, "{r:?}");
        assert!(r.contains(&[(100, 101), (101, 102), (102, 103)].into_iter().collect()));
        assert!(r.contains(&[(200, 300), (300, 301)].into_iter().collect()));
        assert!(r.contains(&[(301, 400), (100, 400)].into_iter().collect()), "the hem run wraps round the loop's start");
        assert_eq!(runs(&welded, &partner, 0.0).len(), welded.len(), "0 holds every edge");
    }

    #[test]
    fn both_sides_of_a_seam_are_cut_at_the_same_welded_vertices() {
        // Panel A runs along the seam from welded 100 to 110, panel B from 110 back to 100.
        let a: Vec<u32> = (100..=110).chain([500]).collect();
        let b: Vec<u32> = (100..=110).rev().chain([600]).collect();
        let seam = |welded: &[u32], partner: u32| {
            let p: Vec<Option<u32>> = (0..welded.len()).map(|k| (k < 10).then_some(partner)).collect();
            let mut r = runs(welded, &p, 0.3);
            r.retain(|run| run.iter().all(|&(i, j)| j < 500 && i.abs_diff(j) == 1));
            r.sort();
            r
        };
        let (from_a, from_b) = (seam(&a, 1), seam(&b, 0));
        let total: f64 = (100..110).map(|k| seam_length(k, k + 1)).sum();
        assert_eq!(from_a.len(), (total / 0.3).ceil() as usize, "{from_a:?}");
        assert_eq!(from_a, from_b, "the two sides must be cut alike");
        let piece = |run: &BTreeSet<(u32, u32)>| run.iter().map(|&(i, j)| seam_length(i, j)).sum::<f64>();
        assert!(from_a.iter().all(|run| piece(run) <= 0.3 + 0.2), "pieces near the length asked for: {from_a:?}");
    }

    #[test]
    fn a_dart_tip_and_a_closed_seam_loop() {
        // A cone cut open: the seam to itself goes up one side to the tip and down the other,
        // the same welded vertices in reverse; the tip must end a run.
        let welded = [100, 101, 102, 103, 102, 101, 100, 400];
        let partner = [Some(0), Some(0), Some(0), Some(0), Some(0), Some(0), None, None];
        let r = runs(&welded, &partner, 10.0);
        let sides: Vec<_> = r.iter().filter(|run| run.contains(&(100, 101))).collect();
        assert_eq!(sides.len(), 2, "one run per side of the dart: {r:?}");
        assert_eq!(sides[0], sides[1]);
        // A loop sewn all round to one panel (a sleeve head into an armhole) is one run.
        let ring: Vec<u32> = (100..110).collect();
        assert_eq!(runs(&ring, &[Some(3); 10], 10.0).len(), 1);
    }

    #[test]
    fn a_boundary_that_is_not_simple_loops_holds_every_edge() {
        // Two loops through one vertex (a bow tie): vertex 0 has two outgoing edges.
        let edges = [[0, 1], [1, 2], [2, 0], [0, 3], [3, 4], [4, 0]];
        let r = boundary_runs(&edges, |v| v, |_| None, |_| 1.0, 10.0);
        assert_eq!(r.len(), edges.len());
    }

    #[test]
    fn seam_pairs_are_put_in_order_along_the_seam() {
        // Welded chain 0 – 1 – 2 – 3, side A split vertices 10…13, side B 20…23; given shuffled
        // and partly reversed, they come back as a walk from one end.
        let mut weld = vec![0u32; 24];
        for k in 0..4 {
            weld[10 + k] = k as u32;
            weld[20 + k] = k as u32;
        }
        let pairs = vec![([12, 13], [22, 23]), ([11, 10], [21, 20]), ([12, 11], [22, 21])];
        let chain = along_the_seam(pairs, &weld);
        let walk: Vec<u32> = chain.iter().map(|(e, _)| weld[e[0] as usize]).collect();
        assert!(walk == [0, 1, 2] || walk == [3, 2, 1], "{chain:?}");
        for (k, (e, f)) in chain.iter().enumerate() {
            assert_eq!(weld[e[0] as usize], weld[f[0] as usize], "the sides stay paired and alike");
            if k > 0 {
                assert_eq!(weld[chain[k - 1].0[1] as usize], weld[e[0] as usize], "not a walk: {chain:?}");
            }
        }
        // A branching seam (three pairs at welded 1) is left as given.
        let branching = vec![([10, 11], [20, 21]), ([11, 12], [21, 22]), ([11, 13], [21, 23])];
        assert_eq!(along_the_seam(branching.clone(), &weld), branching);
    }

    #[test]
    fn notches_go_where_the_two_sides_meet() {
        // A 0.5 m seam of 50 edges; the sides agree everywhere: the ends and two inside notches
        // (⌈0.5 / 0.2⌉ = 3 spans) at a third and two thirds.
        let a: Vec<f64> = (0..=50).map(|k| 0.01 * k as f64).collect();
        assert_eq!(notch_positions(&a, &a, 0.2, 5e-4), vec![0, 17, 33, 50]);
        // Side b runs 1 cm ahead in the first half and meets a again from k = 30 on: only the
        // second inside notch finds a vertex where they agree.
        let b: Vec<f64> = a.iter().enumerate().map(|(k, &x)| if k > 0 && k < 30 { x + 0.01 } else { x }).collect();
        assert_eq!(notch_positions(&a, &b, 0.2, 5e-4), vec![0, 33, 50]);
        // A short seam still gets its middle notch.
        assert_eq!(notch_positions(&a[..11], &a[..11], 0.2, 5e-4), vec![0, 5, 10]);
    }
}
