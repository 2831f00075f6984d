//! Assembly of the total potential energy, its gradient and its sparse Hessian.
//!
//! The sparsity pattern (over the free degrees of freedom) is built once; every element
//! entry knows the slot of the value array it adds into ("symbolic once, numeric many").
//! The Hessian is stored with both triangles (full symmetric CSC) so it can be used for
//! Cholesky (lower side), matrix-vector products and dense conversion alike.

use super::element::ElementError;
use super::Model;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use nalgebra::{Matrix3, Vector3};

const NONE: u32 = u32::MAX;

/// Value slots of one active bar with `k` node slots (its two ends are interpolated from
/// 4 nodes each for a point, more for a pad, see `element::Attachment`): `k x k` node blocks
/// of 3 columns.
fn actuator_slots(k: usize) -> usize {
    3 * k * k
}

/// Which degrees of freedom are free (unknown) and which are prescribed.
#[derive(Debug, Clone, PartialEq)]
pub struct DofMap {
    /// For every full DOF, its index among the free DOFs, or `None` when prescribed.
    free_index: Vec<Option<usize>>,
    /// Full DOF index of every free DOF.
    free: Vec<usize>,
}

impl DofMap {
    /// All `n` DOFs free.
    pub fn all_free(n: usize) -> Self {
        Self { free_index: (0..n).map(Some).collect(), free: (0..n).collect() }
    }

    /// DOFs with `fixed[d] == true` prescribed, the rest free.
    pub fn from_fixed(fixed: &[bool]) -> Self {
        let mut free = Vec::new();
        let free_index = fixed
            .iter()
            .enumerate()
            .map(|(d, &f)| {
                (!f).then(|| {
                    free.push(d);
                    free.len() - 1
                })
            })
            .collect();
        Self { free_index, free }
    }

    /// Number of free DOFs.
    pub fn free_count(&self) -> usize {
        self.free.len()
    }

    /// Number of DOFs in all.
    pub fn dof_count(&self) -> usize {
        self.free_index.len()
    }

    /// Free index of full DOF `d`.
    pub fn free_index(&self, d: usize) -> Option<usize> {
        self.free_index[d]
    }

    /// Full DOF indices of the free DOFs.
    pub fn free_dofs(&self) -> &[usize] {
        &self.free
    }

    /// Whether full DOF `d` is prescribed.
    pub fn is_fixed(&self, d: usize) -> bool {
        self.free_index[d].is_none()
    }

    /// The free entries of a full vector.
    pub fn restrict(&self, full: &[f64]) -> Vec<f64> {
        self.free.iter().map(|&d| full[d]).collect()
    }

    /// Adds a free-DOF vector into a full one: `full[free[i]] += s * v[i]`.
    pub fn add_expanded(&self, full: &mut [f64], v: &[f64], s: f64) {
        for (&d, &vi) in self.free.iter().zip(v) {
            full[d] += s * vi;
        }
    }
}

/// Strain energy by element family and the potential of the external loads, J.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct EnergyParts {
    /// Bars (stretching and shearing).
    pub bars: f64,
    /// Hinges (bending and twisting).
    pub hinges: f64,
    /// Active bars.
    pub actuators: f64,
    /// `-f . (x - X)`.
    pub external: f64,
}

impl EnergyParts {
    /// Total potential energy `Pi`.
    pub fn total(&self) -> f64 {
        self.bars + self.hinges + self.actuators + self.external
    }

    /// Stored strain energy (without the load potential).
    pub fn strain(&self) -> f64 {
        self.bars + self.hinges + self.actuators
    }
}

/// Which tangent [`Assembler::modified_hessian`] assembles. Both modifications keep energy
/// and gradient; they only drop terms of the Hessian that can make it indefinite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TangentKind {
    /// The exact Hessian of `Pi`.
    Exact,
    /// Compressed bars without their negative geometric stiffness `N/L (I - e e^T)`
    /// ([`crate::model::Bar::tension_only_block`]); hinges exact.
    TensionOnly,
    /// Tension-only bars and Gauss-Newton hinges `k grad theta grad theta^T`
    /// ([`crate::model::Hinge::gauss_newton_blocks`]): every element block is positive
    /// semi-definite, so the tangent is positive definite wherever the supports leave no
    /// first-order mechanism.
    Convex,
}

/// Energy, gradient and Hessian assembler for one model topology and one set of free DOFs.
///
/// Element slots are kept per node block: for an element with nodes `n_0 .. n_{N-1}`, entry
/// `3 (a N + b) + c` is the value-array slot of the first free row of node `n_a` in the column
/// of DOF `3 n_b + c` (or `NONE` when that DOF is prescribed). The free rows of a node are
/// consecutive in every column (the pattern is a node pattern restricted to the free DOFs), so
/// the row of the `r`-th free DOF of `n_a` is that slot plus `r`.
#[derive(Debug, Clone)]
pub struct Assembler {
    dofs: DofMap,
    symbolic: SymbolicSparseColMat<usize>,
    /// Per node: bit `c` set when DOF `3 n + c` is free.
    node_free: Vec<u8>,
    /// Block slots of the bars (12 each), then the actuators (`3 k^2` each for `k` node
    /// slots), then the hinges (48 each).
    slots: Vec<u32>,
    /// Start of every actuator's slots (one more entry: the hinges' start).
    actuator_offsets: Vec<usize>,
    hinge_offset: usize,
    diagonal_slots: Vec<usize>,
    reference: Vec<f64>,
}

/// Bit mask of a node whose three DOFs are free.
const ALL_FREE: u8 = 0b111;

impl Assembler {
    /// Builds the sparsity pattern of the Hessian restricted to the free DOFs of `dofs`.
    ///
    /// Column `3 n_b + c` holds the free rows of every node that shares an element with `n_b`
    /// (in node order), or only its diagonal when `n_b` belongs to no element. One pass over
    /// the nodes with a node-element incidence list and a marker array: no per-column lists,
    /// no sorting of DOF pairs and no searches.
    pub fn new(model: &Model, dofs: DofMap) -> Self {
        let nf = dofs.free_count();
        let nodes = dofs.dof_count().div_ceil(3);
        let free = |d: usize| d < dofs.dof_count() && !dofs.is_fixed(d);
        let node_free: Vec<u8> = (0..nodes)
            .map(|n| (0..3).filter(|&c| free(3 * n + c)).fold(0, |m, c| m | 1 << c))
            .collect();
        // the first free index of every node (meaningful when it has a free DOF)
        let first_free: Vec<usize> = (0..nodes)
            .map(|n| {
                (0..3)
                    .filter(|&c| free(3 * n + c))
                    .find_map(|c| dofs.free_index(3 * n + c))
                    .unwrap_or(0)
            })
            .collect();
        let (nb, na) = (model.bars.len(), model.actuators.len());
        let actuator_nodes: Vec<Vec<usize>> = model.actuators.iter().map(|a| a.nodes()).collect();
        let mut actuator_offsets = vec![12 * nb];
        for ns in &actuator_nodes {
            actuator_offsets.push(actuator_offsets.last().unwrap_or(&0) + actuator_slots(ns.len()));
        }
        let hinge_offset = actuator_offsets[na];
        let element = |e: usize| -> (&[usize], usize) {
            if e < nb {
                (&model.bars[e].nodes, 12 * e)
            } else if e < nb + na {
                (&actuator_nodes[e - nb], actuator_offsets[e - nb])
            } else {
                let h = e - nb - na;
                (&model.hinges[h].nodes, hinge_offset + 48 * h)
            }
        };
        let elements = nb + na + model.hinges.len();
        // node -> (element, local position) incidence, CSR
        let mut start = vec![0usize; nodes + 1];
        for e in 0..elements {
            for &n in element(e).0 {
                start[n + 1] += 1;
            }
        }
        for n in 0..nodes {
            start[n + 1] += start[n];
        }
        let mut incidence = vec![(0u32, 0u8); start[nodes]];
        let mut cursor = start.clone();
        for e in 0..elements {
            for (l, &n) in element(e).0.iter().enumerate() {
                incidence[cursor[n]] = (e as u32, l as u8);
                cursor[n] += 1;
            }
        }
        let mut slots = vec![NONE; hinge_offset + 48 * model.hinges.len()];
        let mut diagonal_slots = Vec::with_capacity(nf);
        let mut col_ptr = Vec::with_capacity(nf + 1);
        col_ptr.push(0);
        let mut row_idx: Vec<usize> = Vec::new();
        let mut mark = vec![usize::MAX; nodes];
        let mut offset_of = vec![0usize; nodes];
        let mut adjacent: Vec<usize> = Vec::new();
        let mut rows: Vec<usize> = Vec::new();
        for n in 0..nodes {
            let mask = node_free[n];
            if mask == 0 {
                continue;
            }
            let inc = &incidence[start[n]..start[n + 1]];
            adjacent.clear();
            for &(e, _) in inc {
                for &m in element(e as usize).0 {
                    if mark[m] != n {
                        mark[m] = n;
                        adjacent.push(m);
                    }
                }
            }
            adjacent.sort_unstable();
            rows.clear();
            for &m in &adjacent {
                offset_of[m] = rows.len();
                let count = node_free[m].count_ones() as usize;
                rows.extend(first_free[m]..first_free[m] + count);
            }
            let mut column = [NONE; 3];
            for c in (0..3).filter(|c| mask & 1 << c != 0) {
                let s = row_idx.len();
                column[c] = u32::try_from(s).expect("fewer than 2^32 Hessian entries");
                if adjacent.is_empty() {
                    row_idx.push(col_ptr.len() - 1);
                    diagonal_slots.push(s);
                } else {
                    row_idx.extend_from_slice(&rows);
                    let rank = (mask & ((1 << c) - 1)).count_ones() as usize;
                    diagonal_slots.push(s + offset_of[n] + rank);
                }
                col_ptr.push(row_idx.len());
            }
            for &(e, b) in inc {
                let (ns, base) = element(e as usize);
                let (k, b) = (ns.len(), b as usize);
                for (a, &m) in ns.iter().enumerate() {
                    for c in 0..3 {
                        slots[base + 3 * (a * k + b) + c] =
                            if column[c] == NONE { NONE } else { column[c] + offset_of[m] as u32 };
                    }
                }
            }
        }
        u32::try_from(row_idx.len()).expect("fewer than 2^32 Hessian entries");
        debug_assert_eq!(col_ptr.len(), nf + 1);
        let symbolic = SymbolicSparseColMat::new_checked(nf, nf, col_ptr, None, row_idx);
        Self {
            dofs,
            symbolic,
            node_free,
            slots,
            actuator_offsets,
            hinge_offset,
            diagonal_slots,
            reference: model.reference_positions(),
        }
    }

    /// The DOF map this assembler was built for.
    pub fn dofs(&self) -> &DofMap {
        &self.dofs
    }

    /// Sparsity pattern of the free-DOF Hessian (both triangles).
    pub fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        self.symbolic.as_ref()
    }

    /// Number of stored Hessian entries.
    pub fn nnz(&self) -> usize {
        self.symbolic.row_idx().len()
    }

    /// Value-array slots of the diagonal entries (for shifts `K + tau I`).
    pub fn diagonal_slots(&self) -> &[usize] {
        &self.diagonal_slots
    }

    /// A sparse matrix view of `values` on this pattern.
    pub fn matrix<'a>(&'a self, values: &'a [f64]) -> SparseColMatRef<'a, usize, f64> {
        SparseColMatRef::new(self.symbolic.as_ref(), values)
    }

    /// Energy split of the model in configuration `x` (flattened positions).
    ///
    /// Uses lengths and angles only (no derivatives): this is the line search's merit
    /// function. A collapsed hinge is an error; a zero-length bar has a finite energy.
    pub fn energy(&self, model: &Model, x: &[f64]) -> Result<EnergyParts, ElementError> {
        let actuators = model
            .actuators
            .iter()
            .map(|a| {
                let s = a.length(x) - a.rest_length;
                0.5 * a.rate() * s * s
            })
            .sum();
        let mut e = EnergyParts {
            bars: model.bars.iter().map(|b| b.energy(x)).sum(),
            actuators,
            ..Default::default()
        };
        for (i, h) in model.hinges.iter().enumerate() {
            e.hinges += h.values(h.angle(x).map_err(|er| er.at(i))?).0;
        }
        e.external = -model
            .forces
            .iter()
            .zip(x.iter().zip(&self.reference))
            .map(|(f, (xi, x0))| f * (xi - x0))
            .sum::<f64>();
        Ok(e)
    }

    /// Internal force vector `dE_strain/dx` over all DOFs (full length `3 n`).
    ///
    /// Returns the largest element force component, the scale of the round-off floor of
    /// the assembled residual.
    pub fn internal_force(
        &self,
        model: &Model,
        x: &[f64],
        out: &mut [f64],
    ) -> Result<f64, ElementError> {
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut scale = 0.0_f64;
        for (i, b) in model.bars.iter().enumerate() {
            let (_, f, _) = b.force_block(x, false).map_err(|er| er.at(i))?;
            scale = scale.max(f.amax());
            scatter_pair(out, &b.nodes, &f);
        }
        for (i, a) in model.actuators.iter().enumerate() {
            let (_, g, _) = a.derivatives(x, false).map_err(|er| er.at(i))?;
            scale = scale.max(g.amax());
            a.spread(&g, out);
        }
        for (i, h) in model.hinges.iter().enumerate() {
            let (_, g) = h.energy_gradient(x).map_err(|er| er.at(i))?;
            scale = scale.max(amax(&g));
            scatter_nodes(out, &h.nodes, &g);
        }
        Ok(scale)
    }

    /// Full gradient of `Pi`: internal force minus external force (length `3 n`).
    ///
    /// Returns the force scale `max(largest element force component, largest |f|)`.
    pub fn gradient(&self, model: &Model, x: &[f64], out: &mut [f64]) -> Result<f64, ElementError> {
        let mut scale = self.internal_force(model, x, out)?;
        for (o, f) in out.iter_mut().zip(&model.forces) {
            *o -= f;
            scale = scale.max(f.abs());
        }
        Ok(scale)
    }

    /// Hessian values of `Pi` on the free DOFs, written into `values` (length `nnz`).
    pub fn hessian(
        &self,
        model: &Model,
        x: &[f64],
        values: &mut [f64],
    ) -> Result<(), ElementError> {
        self.assemble(model, x, values, None, TangentKind::Exact).map(|_| ())
    }

    /// Hessian values of a modified tangent ([`TangentKind`]), written into `values`.
    /// Newton falls back on these where the exact tangent is indefinite.
    pub fn modified_hessian(
        &self,
        model: &Model,
        x: &[f64],
        kind: TangentKind,
        values: &mut [f64],
    ) -> Result<(), ElementError> {
        self.assemble(model, x, values, None, kind).map(|_| ())
    }

    /// Hessian values and the full gradient of `Pi` in one pass over the elements.
    /// Returns the force scale as [`Assembler::gradient`] does.
    pub fn tangent(
        &self,
        model: &Model,
        x: &[f64],
        values: &mut [f64],
        grad: &mut [f64],
    ) -> Result<f64, ElementError> {
        self.assemble(model, x, values, Some(grad), TangentKind::Exact)
    }

    /// One pass over the elements: each element's node blocks `K_ab` go straight from its
    /// kernel into the value array, without forming element matrices.
    fn assemble(
        &self,
        model: &Model,
        x: &[f64],
        values: &mut [f64],
        mut grad: Option<&mut [f64]>,
        kind: TangentKind,
    ) -> Result<f64, ElementError> {
        values.iter_mut().for_each(|v| *v = 0.0);
        if let Some(g) = grad.as_deref_mut() {
            g.iter_mut().for_each(|v| *v = 0.0);
        }
        let free = &self.node_free;
        let mut scale = 0.0_f64;
        for (i, b) in model.bars.iter().enumerate() {
            let block = match kind {
                TangentKind::Exact => b.force_block(x, true),
                TangentKind::TensionOnly | TangentKind::Convex => b.tension_only_block(x),
            };
            let (_, f, h) = block.map_err(|er| er.at(i))?;
            let Some(h) = h else { unreachable!("the Hessian was asked for") };
            let slots = &self.slots[12 * i..12 * (i + 1)];
            let [ni, nj] = b.nodes;
            let (fi, fj) = (free[ni], free[nj]);
            if fi == ALL_FREE && fj == ALL_FREE {
                let minus = -h;
                add_free_block(values, &slots[0..3], &h);
                add_free_block(values, &slots[3..6], &minus);
                add_free_block(values, &slots[6..9], &minus);
                add_free_block(values, &slots[9..12], &h);
            } else {
                add_block(values, &slots[0..3], fi, |r, c| h[(r, c)]);
                add_block(values, &slots[3..6], fi, |r, c| -h[(r, c)]);
                add_block(values, &slots[6..9], fj, |r, c| -h[(r, c)]);
                add_block(values, &slots[9..12], fj, |r, c| h[(r, c)]);
            }
            if let Some(out) = grad.as_deref_mut() {
                scale = scale.max(f.amax());
                scatter_pair(out, &b.nodes, &f);
            }
        }
        for (i, a) in model.actuators.iter().enumerate() {
            let (_, g, h) = a.derivatives(x, true).map_err(|er| er.at(i))?;
            let Some(h) = h else { unreachable!("the Hessian was asked for") };
            let slots = &self.slots[self.actuator_offsets[i]..self.actuator_offsets[i + 1]];
            // W^T H W: node block (k, l) is w_k w_l H[end(k), end(l)]
            let n = a.node_count();
            for k in (0..n).filter(|&k| a.weight(k) != 0.0) {
                let (ek, wk, nk) = (a.slot(k).0, a.weight(k), a.node(k));
                for l in (0..n).filter(|&l| a.weight(l) != 0.0) {
                    let w = wk * a.weight(l);
                    let (p, q) = (3 * ek, 3 * a.slot(l).0);
                    let s = &slots[3 * (n * k + l)..][..3];
                    add_block(values, s, free[nk], |r, c| w * h[(p + r, q + c)]);
                }
            }
            if let Some(out) = grad.as_deref_mut() {
                scale = scale.max(g.amax());
                a.spread(&g, out);
            }
        }
        let mut blocks = [[Matrix3::zeros(); 4]; 4];
        for (i, hg) in model.hinges.iter().enumerate() {
            let base = self.hinge_offset + 48 * i;
            let slots = &self.slots[base..base + 48];
            let (_, g) = match kind {
                TangentKind::Exact | TangentKind::TensionOnly => hg.tangent_blocks(x, &mut blocks),
                TangentKind::Convex => hg.gauss_newton_blocks(x, &mut blocks),
            }
            .map_err(|er| er.at(i))?;
            let masks = hg.nodes.map(|n| free[n]);
            if masks == [ALL_FREE; 4] {
                for (cols, k) in slots.chunks_exact(3).zip(blocks.iter().flatten()) {
                    add_free_block(values, cols, k);
                }
            } else {
                for (a, row) in blocks.iter().enumerate() {
                    for (b, k) in row.iter().enumerate() {
                        add_block(values, &slots[3 * (4 * a + b)..][..3], masks[a], |r, c| {
                            k[(r, c)]
                        });
                    }
                }
            }
            if let Some(out) = grad.as_deref_mut() {
                scale = scale.max(amax(&g));
                scatter_nodes(out, &hg.nodes, &g);
            }
        }
        if let Some(out) = grad {
            for (o, f) in out.iter_mut().zip(&model.forces) {
                *o -= f;
                scale = scale.max(f.abs());
            }
        }
        Ok(scale)
    }

    /// A zeroed value array of the right length.
    pub fn new_values(&self) -> Vec<f64> {
        vec![0.0; self.nnz()]
    }

    /// Dense copy of the free-DOF Hessian (for small models and eigen analysis).
    pub fn dense(&self, values: &[f64]) -> faer::Mat<f64> {
        let n = self.dofs.free_count();
        let s = self.symbolic.as_ref();
        let mut m = faer::Mat::zeros(n, n);
        for c in 0..n {
            for p in s.col_ptr()[c]..s.col_ptr()[c + 1] {
                m[(s.row_idx()[p], c)] = values[p];
            }
        }
        m
    }

    /// `y = K v` with the free-DOF Hessian `values`.
    pub fn multiply(&self, values: &[f64], v: &[f64], y: &mut [f64]) {
        let s = self.symbolic.as_ref();
        y.iter_mut().for_each(|t| *t = 0.0);
        for (c, vc) in v.iter().enumerate() {
            for p in s.col_ptr()[c]..s.col_ptr()[c + 1] {
                y[s.row_idx()[p]] += values[p] * vc;
            }
        }
    }
}

/// Adds the 3 x 3 block `k(r, c)` (row node with free-DOF mask `row_free`) into the value
/// array at the block slots `cols` of its three columns (see [`Assembler`]).
#[inline(always)]
fn add_block(values: &mut [f64], cols: &[u32], row_free: u8, k: impl Fn(usize, usize) -> f64) {
    for (c, &s) in cols.iter().enumerate().take(3) {
        if s == NONE {
            continue;
        }
        let s = s as usize;
        if row_free == ALL_FREE {
            let v = &mut values[s..s + 3];
            v[0] += k(0, c);
            v[1] += k(1, c);
            v[2] += k(2, c);
        } else {
            for (o, r) in (0..3).filter(|r| row_free & 1 << r != 0).enumerate() {
                values[s + o] += k(r, c);
            }
        }
    }
}

/// [`add_block`] for a row node with all DOFs free and a column node with all DOFs free.
#[inline(always)]
fn add_free_block(values: &mut [f64], cols: &[u32], k: &Matrix3<f64>) {
    for (c, &s) in cols.iter().enumerate().take(3) {
        let s = s as usize;
        let v = &mut values[s..s + 3];
        v[0] += k[(0, c)];
        v[1] += k[(1, c)];
        v[2] += k[(2, c)];
    }
}

#[inline(always)]
fn amax<const N: usize>(g: &[Vector3<f64>; N]) -> f64 {
    g.iter().fold(0.0_f64, |m, v| m.max(v.amax()))
}

#[inline(always)]
fn scatter_nodes<const N: usize>(out: &mut [f64], nodes: &[usize; N], g: &[Vector3<f64>; N]) {
    for (&n, ga) in nodes.iter().zip(g) {
        let o = &mut out[3 * n..3 * n + 3];
        o[0] += ga[0];
        o[1] += ga[1];
        o[2] += ga[2];
    }
}

/// Scatters the bar gradient `[-f, f]`.
#[inline(always)]
fn scatter_pair(out: &mut [f64], nodes: &[usize; 2], f: &Vector3<f64>) {
    scatter_nodes(out, nodes, &[-f, *f]);
}

#[cfg(test)]
#[path = "assembly_tests.rs"]
mod tests;
