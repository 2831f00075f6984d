//! Broad phase: the pairs of axis-aligned boxes that overlap, found on a uniform grid.
//!
//! Every box is entered in the grid cells it covers; two boxes that overlap share at least
//! the cell of the lowest corner of their intersection `max(lo_a, lo_b)`, and the pair is
//! reported from that cell only (so once). Each cell's list is sorted by the boxes' lowest
//! `x` and swept (a box meets no later one that starts beyond its end). The cell side is the mean box extent, enlarged
//! until the grid has at most [`CELLS_PER_BOX`] cells per box; when the boxes would fill more
//! than `CELLS_PER_BOX` entries per box in all (boxes far larger than the mean), every pair
//! is tested instead. Both bounds keep the memory linear in the number of boxes on any input.

use nalgebra::Vector3;

/// Bound on the grid cells, and on the grid entries, per box.
pub const CELLS_PER_BOX: usize = 64;

/// An axis-aligned box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lowest corner, m.
    pub lo: Vector3<f64>,
    /// Highest corner, m.
    pub hi: Vector3<f64>,
}

impl Aabb {
    /// The box of some points.
    pub fn of(points: &[Vector3<f64>]) -> Self {
        let mut b =
            Self { lo: Vector3::repeat(f64::INFINITY), hi: Vector3::repeat(f64::NEG_INFINITY) };
        for p in points {
            b.lo = b.lo.inf(p);
            b.hi = b.hi.sup(p);
        }
        b
    }

    /// The box grown by `margin` on every side.
    pub fn grown(&self, margin: f64) -> Self {
        Self { lo: self.lo.add_scalar(-margin), hi: self.hi.add_scalar(margin) }
    }

    /// Whether two closed boxes overlap.
    pub fn overlaps(&self, other: &Self) -> bool {
        let (a, b) = (self, other);
        a.lo.x <= b.hi.x
            && b.lo.x <= a.hi.x
            && a.lo.y <= b.hi.y
            && b.lo.y <= a.hi.y
            && a.lo.z <= b.hi.z
            && b.lo.z <= a.hi.z
    }

    /// The Euclidean distance between two boxes (zero when they overlap): a lower bound of
    /// the distance between anything inside them, m.
    pub fn distance(&self, other: &Self) -> f64 {
        let gap = Vector3::from_fn(|k, _| {
            (other.lo[k] - self.hi[k]).max(self.lo[k] - other.hi[k]).max(0.0)
        });
        gap.norm()
    }
}

/// The pairs `(a, b)`, `a < b`, of boxes that overlap (in no particular order).
pub fn overlapping_pairs(boxes: &[Aabb]) -> Vec<(u32, u32)> {
    grid_pairs(boxes).unwrap_or_else(|| all_pairs(boxes))
}

/// Every overlapping pair by testing all of them.
pub fn all_pairs(boxes: &[Aabb]) -> Vec<(u32, u32)> {
    let mut pairs = Vec::new();
    for a in 0..boxes.len() {
        for b in a + 1..boxes.len() {
            if boxes[a].overlaps(&boxes[b]) {
                pairs.push((a as u32, b as u32));
            }
        }
    }
    pairs
}

/// The grid cell of a point, per axis, clamped to the grid (`floor` is monotone, so the
/// cell of `max(p, q)` is the larger of the cells of `p` and `q`, axis by axis).
fn cell_of(p: &Vector3<f64>, origin: &Vector3<f64>, side: f64, dims: &[usize; 3]) -> [u32; 3] {
    std::array::from_fn(|k| {
        let c = ((p[k] - origin[k]) / side).floor();
        if c > 0.0 {
            (c as usize).min(dims[k] - 1) as u32
        } else {
            0
        }
    })
}

/// The overlapping pairs found on the grid; `None` when the grid would need more than
/// `CELLS_PER_BOX` entries per box (or the boxes are not finite).
fn grid_pairs(boxes: &[Aabb]) -> Option<Vec<(u32, u32)>> {
    let n = boxes.len();
    if n < 2 || n > u32::MAX as usize / CELLS_PER_BOX {
        return (n < 2).then(Vec::new);
    }
    let lo = boxes.iter().fold(Vector3::repeat(f64::INFINITY), |a, b| a.inf(&b.lo));
    let hi = boxes.iter().fold(Vector3::repeat(f64::NEG_INFINITY), |a, b| a.sup(&b.hi));
    let extent = hi - lo;
    if !extent.iter().all(|e| e.is_finite() && *e >= 0.0) {
        return None;
    }
    let mean = boxes.iter().map(|b| (b.hi - b.lo).max()).sum::<f64>() / n as f64;
    let mut side = if mean > 0.0 { mean } else { extent.max().max(f64::MIN_POSITIVE) };
    let limit = (CELLS_PER_BOX * n) as f64;
    let count = |side: f64| extent.iter().map(|e| (e / side).floor() + 1.0).product::<f64>();
    while !(count(side) <= limit) {
        side *= 2.0;
        if !side.is_finite() {
            return None;
        }
    }
    let dims: [usize; 3] = std::array::from_fn(|k| (extent[k] / side).floor() as usize + 1);
    let key = |c: [u32; 3]| (c[2] as usize * dims[1] + c[1] as usize) * dims[0] + c[0] as usize;
    let lows: Vec<[u32; 3]> = boxes.iter().map(|b| cell_of(&b.lo, &lo, side, &dims)).collect();
    let highs: Vec<[u32; 3]> = boxes.iter().map(|b| cell_of(&b.hi, &lo, side, &dims)).collect();
    let span =
        |l: &[u32; 3], h: &[u32; 3]| (0..3).map(|k| (h[k] - l[k] + 1) as usize).product::<usize>();
    let entries: usize = lows.iter().zip(&highs).map(|(l, h)| span(l, h)).sum::<usize>();
    if entries > CELLS_PER_BOX * n {
        return None;
    }
    // counting sort of the (cell, box) entries by cell
    let cells = dims.iter().product::<usize>();
    let mut start = vec![0u32; cells + 1];
    let each = |l: &[u32; 3], h: &[u32; 3], f: &mut dyn FnMut([u32; 3])| {
        for z in l[2]..=h[2] {
            for y in l[1]..=h[1] {
                for x in l[0]..=h[0] {
                    f([x, y, z]);
                }
            }
        }
    };
    for (l, h) in lows.iter().zip(&highs) {
        each(l, h, &mut |c| start[key(c) + 1] += 1);
    }
    for c in 0..cells {
        start[c + 1] += start[c];
    }
    // filled in the order of the boxes' lowest x, so that each cell's list is sorted by it
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by(|&a, &b| boxes[a as usize].lo.x.total_cmp(&boxes[b as usize].lo.x));
    let mut fill = start.clone();
    let mut members = vec![0u32; entries];
    for &i in &order {
        let (l, h) = (&lows[i as usize], &highs[i as usize]);
        each(l, h, &mut |c| {
            let k = key(c);
            members[fill[k] as usize] = i;
            fill[k] += 1;
        });
    }
    let mut pairs = Vec::with_capacity(2 * entries);
    for z in 0..dims[2] as u32 {
        for y in 0..dims[1] as u32 {
            for x in 0..dims[0] as u32 {
                let cell = [x, y, z];
                let k = key(cell);
                let group = &members[start[k] as usize..start[k + 1] as usize];
                for (m, &a) in group.iter().enumerate() {
                    let (ba, la) = (&boxes[a as usize], &lows[a as usize]);
                    for &b in &group[m + 1..] {
                        let bb = &boxes[b as usize];
                        if bb.lo.x > ba.hi.x {
                            break; // sweep: the rest of the cell lies beyond a along x
                        }
                        let lb = &lows[b as usize];
                        // report the pair from the cell of the intersection's lowest corner
                        let home = la[0].max(lb[0]) == cell[0]
                            && la[1].max(lb[1]) == cell[1]
                            && la[2].max(lb[2]) == cell[2];
                        if home && ba.overlaps(bb) {
                            pairs.push((a.min(b), a.max(b)));
                        }
                    }
                }
            }
        }
    }
    Some(pairs)
}
