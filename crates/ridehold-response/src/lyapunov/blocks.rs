//! The second-order solver on decoupled blocks: when the coordinates split into groups that no
//! mass, spring or damper connects (the full car's symmetric and antisymmetric motions), and
//! the noise does not couple them, $P$ is block diagonal and each block is its own
//! second-order Lyapunov equation.
//!
//! With $F$ and $H$ block diagonal over the groups, the cross block $P_{ab}$ solves the
//! Sylvester equation $A_aP_{ab} + P_{ab}A_b^T + Q_{ab} = 0$, whose solution is zero when
//! $Q_{ab} = 0$. The noise term of two mirror-image tracks cancels between the groups only up
//! to rounding (the sum $t_1 + t_2 - t_1 - t_2$ of the left and right terms is not exactly
//! zero in floating point), so a cross entry is taken as zero when it is below
//! [`COUPLING_FLOOR`] of the geometric mean of its two diagonal entries: the dropped coupling
//! changes every variance by that fraction at most, far below [`super::CERTIFIED_TOLERANCE`].
//! Otherwise the whole problem is solved at once. Each block carries its own accuracy
//! certificate (refinement estimate, and the cross-check of an ill-conditioned block in its
//! mass-normalised coordinates); the cross-checked solution of the whole is assembled from the
//! blocks'.
//!
//! For the full car this turns one system of $7^2 = 49$ unknowns into two of 16 and 9: the
//! factorisation cost falls from $49^3$ to $16^3 + 9^3$.

use super::{SecondOrderWork, CROSS_CHECK_ABOVE};
use crate::ResponseError;

mod coupling;
use coupling::CouplingWork;

/// The relative size of a noise coupling between blocks that is treated as rounding.
pub(crate) const COUPLING_FLOOR: f64 = 1e-13;

#[derive(Debug, Clone)]
struct Block {
    /// The coordinates of the block, ascending.
    coordinates: Vec<usize>,
    /// Their states in the whole: the displacements $c$, then the velocities $n + c$.
    states: Vec<usize>,
    work: SecondOrderWork,
    f: Vec<f64>,
    h: Vec<f64>,
    q: Vec<f64>,
    p: Vec<f64>,
}

impl Block {
    /// The block's part of the row-major $2n\times 2n$ noise term `q` into `q` (the state of
    /// coordinate $c$: its displacement $c$ and its velocity $n + c$).
    fn gather_noise(&mut self, q: &[f64], n: usize) {
        let w = 2 * n;
        let b = self.states.len();
        for (row, &i) in self.q.chunks_exact_mut(b).zip(&self.states) {
            let from = &q[i * w..(i + 1) * w];
            for (x, &j) in row.iter_mut().zip(&self.states) {
                *x = from[j];
            }
        }
    }
}

/// [`SecondOrderWork`] over the blocks of a decoupled system, with the undivided solve as the
/// fallback.
#[derive(Debug, Clone)]
pub(crate) struct BlockSecondOrder {
    n: usize,
    /// The block of each state (the coordinates' displacements, then their velocities).
    state_block: Vec<usize>,
    /// Empty when the coordinates do not split.
    blocks: Vec<Block>,
    /// The undivided solver, built when first needed (its stencil is $O(n^4)$ to set up).
    full: Option<SecondOrderWork>,
    /// The cross-check scaling for the undivided solver.
    scaling: Vec<f64>,
    used_full: bool,
    /// Whether the blocks', and the undivided solver's, factors are of the `f` and `h` of the
    /// last successful [`Self::solve`] (for [`Self::solve_same_matrix`]).
    blocks_current: bool,
    full_current: bool,
    /// The cross-checked solution assembled from the blocks' (empty when no block was
    /// cross-checked).
    checked: Vec<f64>,
    /// $\sqrt{|q_{rr}|}$ of the last right-hand side tested for coupling.
    root_diagonal: Vec<f64>,
    /// The cross blocks of a right-hand side that couples the blocks ([`Self::solve_again`]):
    /// the solver, and the block of $Q$ and of $P$.
    coupling: CouplingWork,
    cross_q: Vec<f64>,
    cross_p: Vec<f64>,
}

impl BlockSecondOrder {
    /// A solver for $n$ coordinates whose couplings are the pairs `connected` (every pair of
    /// coordinates that a mass, damping or stiffness entry joins, for any design value).
    pub(crate) fn new(n: usize, connected: impl IntoIterator<Item = (usize, usize)>) -> Self {
        // union-find over the coordinates
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for (i, j) in connected {
            if i < n && j < n {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
        let mut roots: Vec<usize> = Vec::new();
        let mut block_of = vec![0; n];
        for (i, slot) in block_of.iter_mut().enumerate() {
            let r = root(&mut parent, i);
            let b = match roots.iter().position(|&x| x == r) {
                Some(b) => b,
                None => {
                    roots.push(r);
                    roots.len() - 1
                }
            };
            *slot = b;
        }
        let blocks = if roots.len() > 1 {
            (0..roots.len())
                .map(|b| {
                    let coordinates: Vec<usize> = (0..n).filter(|&i| block_of[i] == b).collect();
                    let m = coordinates.len();
                    Block {
                        states: coordinates
                            .iter()
                            .copied()
                            .chain(coordinates.iter().map(|&c| n + c))
                            .collect(),
                        coordinates,
                        work: SecondOrderWork::new(m),
                        f: vec![0.0; m * m],
                        h: vec![0.0; m * m],
                        q: vec![0.0; 4 * m * m],
                        p: vec![0.0; 4 * m * m],
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        BlockSecondOrder {
            n,
            state_block: block_of.iter().chain(&block_of).copied().collect(),
            blocks,
            full: None,
            scaling: Vec::new(),
            used_full: true,
            blocks_current: false,
            full_current: false,
            checked: Vec::new(),
            root_diagonal: Vec::with_capacity(2 * n),
            coupling: CouplingWork::default(),
            cross_q: Vec::new(),
            cross_p: Vec::new(),
        }
    }

    /// The coordinates of each independent block (none when the system does not split).
    pub(crate) fn groups(&self) -> Vec<Vec<usize>> {
        self.blocks.iter().map(|b| b.coordinates.clone()).collect()
    }

    /// The number of independent blocks (1 when the system does not split).
    pub(crate) fn blocks(&self) -> usize {
        self.blocks.len().max(1)
    }

    /// As [`SecondOrderWork::solve`].
    pub(crate) fn solve(
        &mut self,
        f: &[f64],
        h: &[f64],
        q: &[f64],
        p: &mut [f64],
    ) -> Result<(), ResponseError> {
        self.used_full = true;
        self.blocks_current = false;
        self.full_current = false;
        if self.blocks.is_empty() || !self.noise_decouples(q) {
            self.full_solver().solve(f, h, q, p)?;
            self.full_current = true;
            return Ok(());
        }
        let n = self.n;
        for b in &mut self.blocks {
            let m = b.coordinates.len();
            for (r, &i) in b.coordinates.iter().enumerate() {
                for (c, &j) in b.coordinates.iter().enumerate() {
                    b.f[r * m + c] = f[i * n + j];
                    b.h[r * m + c] = h[i * n + j];
                }
            }
            b.gather_noise(q, n);
            b.work.solve(&b.f, &b.h, &b.q, &mut b.p)?;
        }
        self.scatter(p);
        self.used_full = false;
        self.blocks_current = true;
        Ok(())
    }

    /// As [`Self::solve`] for the `f` and `h` of the last successful [`Self::solve`] and a new
    /// `q` (the same design on another road), to the same bits, reusing the factor of the
    /// same matrix that `q` is solved with when one is held (the blocks' when `q` decouples
    /// them, else the undivided one); else as [`Self::solve`].
    ///
    /// # Errors
    /// As [`Self::solve`].
    pub(crate) fn solve_same_matrix(
        &mut self,
        f: &[f64],
        h: &[f64],
        q: &[f64],
        p: &mut [f64],
    ) -> Result<(), ResponseError> {
        let decouples = !self.blocks.is_empty() && self.noise_decouples(q);
        if decouples && self.blocks_current {
            for b in &mut self.blocks {
                b.gather_noise(q, self.n);
                b.work.solve_same_matrix(&b.f, &b.h, &b.q, &mut b.p)?;
            }
            self.scatter(p);
            self.used_full = false;
            return Ok(());
        }
        if !decouples && self.full_current {
            if let Some(full) = &mut self.full {
                full.solve_same_matrix(f, h, q, p)?;
                self.used_full = true;
                return Ok(());
            }
        }
        self.solve(f, h, q, p)
    }

    /// The blocks' solutions (and cross-checked solutions) assembled into the whole `p`.
    fn scatter(&mut self, p: &mut [f64]) {
        let w = 2 * self.n;
        p[..w * w].fill(0.0);
        let any_checked = self.blocks.iter().any(|b| b.work.cross_checked().is_some());
        self.checked.clear();
        if any_checked {
            self.checked.resize(w * w, 0.0);
        }
        for b in &self.blocks {
            let m = b.states.len();
            let other = b.work.cross_checked().unwrap_or(&b.p);
            for (r, &i) in b.states.iter().enumerate() {
                let (from, to) = (&b.p[r * m..(r + 1) * m], &mut p[i * w..(i + 1) * w]);
                for (&x, &j) in from.iter().zip(&b.states) {
                    to[j] = x;
                }
                if any_checked {
                    let to = &mut self.checked[i * w..(i + 1) * w];
                    for (&x, &j) in other[r * m..(r + 1) * m].iter().zip(&b.states) {
                        to[j] = x;
                    }
                }
            }
        }
    }

    /// As [`SecondOrderWork::solve_again`]: another right-hand side with the `f` and `h` of the
    /// last successful [`Self::solve`], reusing its factorisations. When the last solve was by
    /// blocks and `q` couples them (an output that mixes the groups), the diagonal blocks are
    /// solved with their factors and each cross block by its own reduced Sylvester equation
    /// (`blocks/coupling.rs`: 24 unknowns for the full car, not the undivided system's 49);
    /// only when a block or a cross block is ill-conditioned (a cross-check, or a refinement
    /// estimate above [`CROSS_CHECK_ABOVE`]) is the undivided system factorised (and reused from
    /// then on for the same `f` and `h`).
    ///
    /// # Errors
    /// As [`Self::solve`].
    pub(crate) fn solve_again(
        &mut self,
        f: &[f64],
        h: &[f64],
        q: &[f64],
        p: &mut [f64],
    ) -> Result<(), ResponseError> {
        if self.used_full {
            if let Some(full) = &mut self.full {
                return full.solve_again(f, h, q, p);
            }
            return Err(ResponseError::NotEvaluated);
        }
        if !self.noise_decouples(q) {
            if self.blocks_current && self.solve_coupled(q, p)? {
                return Ok(());
            }
            self.full_solver().solve(f, h, q, p)?;
            // the primal's blocks stay valid for the same f and h; later right-hand sides that
            // couple them reuse this factor
            self.used_full = true;
            self.full_current = true;
            return Ok(());
        }
        for b in &mut self.blocks {
            b.gather_noise(q, self.n);
            b.work.solve_again(&b.f, &b.h, &b.q, &mut b.p)?;
        }
        self.scatter(p);
        Ok(())
    }

    /// [`Self::solve_again`] for a `q` that couples the blocks, by blocks: the diagonal blocks
    /// with their factors, each cross block by [`CouplingWork`]. `false` (and `p` unfinished)
    /// when a block was cross-checked or a cross block's refinement estimate is above
    /// [`CROSS_CHECK_ABOVE`]: the undivided solve decides then.
    ///
    /// # Errors
    /// As [`Self::solve`].
    fn solve_coupled(&mut self, q: &[f64], p: &mut [f64]) -> Result<bool, ResponseError> {
        let (n, w) = (self.n, 2 * self.n);
        for b in &mut self.blocks {
            b.gather_noise(q, n);
            b.work.solve_again(&b.f, &b.h, &b.q, &mut b.p)?;
        }
        self.scatter(p);
        if !self.checked.is_empty() {
            return Ok(false);
        }
        let Self {
            blocks,
            coupling,
            cross_q,
            cross_p,
            ..
        } = self;
        for (i, a) in blocks.iter().enumerate() {
            for b in &blocks[i + 1..] {
                let (sa, sb) = (a.states.len(), b.states.len());
                cross_q.clear();
                for &r in &a.states {
                    cross_q.extend(b.states.iter().map(|&c| q[r * w + c]));
                }
                cross_p.clear();
                cross_p.resize(sa * sb, 0.0);
                let (ma, mb) = (a.coordinates.len(), b.coordinates.len());
                match coupling.solve((&a.f, &a.h, ma), (&b.f, &b.h, mb), cross_q, cross_p) {
                    Ok(()) if coupling.error_estimate <= CROSS_CHECK_ABOVE => {}
                    Ok(()) | Err(ResponseError::Singular) => return Ok(false),
                    Err(e) => return Err(e),
                }
                for (r, &i) in a.states.iter().enumerate() {
                    for (c, &j) in b.states.iter().enumerate() {
                        let x = cross_p[r * sb + c];
                        p[i * w + j] = x;
                        p[j * w + i] = x;
                    }
                }
            }
        }
        Ok(true)
    }

    /// The undivided solver, built when first needed.
    fn full_solver(&mut self) -> &mut SecondOrderWork {
        let (n, scaling) = (self.n, &self.scaling);
        self.full.get_or_insert_with(|| {
            let mut work = SecondOrderWork::new(n);
            if scaling.len() == n {
                work.set_cross_check_scaling(scaling);
            }
            work
        })
    }

    /// Whether every entry of `q` between two blocks is below [`COUPLING_FLOOR`] of its
    /// diagonal scale, $|q_{rc}| \le \epsilon\sqrt{|q_{rr}|}\sqrt{|q_{cc}|}$ (the $2n$ square
    /// roots taken once).
    fn noise_decouples(&mut self, q: &[f64]) -> bool {
        let w = 2 * self.n;
        self.root_diagonal.clear();
        self.root_diagonal
            .extend((0..w).map(|r| q[r * w + r].abs().sqrt()));
        let (block, root) = (&self.state_block, &self.root_diagonal);
        (0..w).all(|r| {
            (0..w).all(|c| {
                block[r] == block[c] || {
                    let v = q[r * w + c];
                    v == 0.0 || v.abs() <= COUPLING_FLOOR * (root[r] * root[c])
                }
            })
        })
    }

    /// As [`SecondOrderWork::cross_checked`]: the undivided solve's, or the whole assembled
    /// from the blocks' (a block that was not cross-checked contributes its solution).
    pub(crate) fn cross_checked(&self) -> Option<&[f64]> {
        if self.used_full {
            self.full.as_ref().and_then(|f| f.cross_checked())
        } else {
            (!self.checked.is_empty()).then_some(&self.checked[..])
        }
    }

    /// As [`SecondOrderWork::set_cross_check_scaling`], for the whole and for each block.
    pub(crate) fn set_cross_check_scaling(&mut self, d: &[f64]) {
        self.scaling = d[..self.n].to_vec();
        if let Some(full) = &mut self.full {
            full.set_cross_check_scaling(d);
        }
        for b in &mut self.blocks {
            let sub: Vec<f64> = b.coordinates.iter().map(|&i| d[i]).collect();
            b.work.set_cross_check_scaling(&sub);
        }
    }
}
