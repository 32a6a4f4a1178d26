//! The exponential of a block-diagonal state matrix, block by block.
//!
//! When the coordinates split into groups that no mass, spring or damper joins (the full car's
//! bounce and pitch against its roll and warp, `lyapunov/blocks.rs`), the state matrix is block
//! diagonal over the groups' states, and so are $e^{A\tau}$ and the part of its adjoint
//! derivative that a design parameter can see: $L(X, E)$ of a block-diagonal $X$ has the
//! diagonal blocks $L(X_{aa}, E_{aa})$, and no design slope has an entry between two groups.
//! Each block gets its own balancing, scaling and Padé factor: for the full car an 8 x 8 and a
//! 6 x 6 one instead of one 14 x 14 (a quarter of the products).

use super::ExpmWork;
use crate::ResponseError;

/// One group's states and its exponential.
#[derive(Debug, Clone)]
struct Block {
    /// The state indices of the group, ascending within displacements, then velocities.
    states: Vec<usize>,
    work: ExpmWork,
    /// The group's rows of a matrix, a vector in and out, and the factors of a direction.
    a: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    left: Vec<f64>,
    right: Vec<f64>,
    out: Vec<f64>,
}

/// [`ExpmWork`] over the blocks of a block-diagonal state matrix of $w$ states, or over the
/// whole when it does not split.
#[derive(Debug, Clone)]
pub(crate) struct BlockExpm {
    w: usize,
    /// The whole, when there is one block.
    whole: Option<ExpmWork>,
    blocks: Vec<Block>,
}

impl BlockExpm {
    /// For $w = 2n$ states whose coordinates split into `groups` (each a list of coordinates;
    /// fewer than two groups: the whole matrix).
    pub(crate) fn new(w: usize, groups: &[Vec<usize>]) -> Self {
        let n = w / 2;
        if groups.len() < 2 {
            return BlockExpm {
                w,
                whole: Some(ExpmWork::new(w)),
                blocks: Vec::new(),
            };
        }
        let blocks = groups
            .iter()
            .map(|coordinates| {
                let states: Vec<usize> = coordinates
                    .iter()
                    .copied()
                    .chain(coordinates.iter().map(|&c| n + c))
                    .collect();
                let b = states.len();
                Block {
                    work: ExpmWork::new(b),
                    a: vec![0.0; b * b],
                    x: vec![0.0; b],
                    y: vec![0.0; b],
                    left: Vec::new(),
                    right: Vec::new(),
                    out: vec![0.0; b * b],
                    states,
                }
            })
            .collect();
        BlockExpm {
            w,
            whole: None,
            blocks,
        }
    }

    /// The group's block of the row-major $w\times w$ `a` into `block.a`.
    fn gather(block: &mut Block, a: &[f64], w: usize) {
        let b = block.states.len();
        for (r, &i) in block.states.iter().enumerate() {
            for (c, &j) in block.states.iter().enumerate() {
                block.a[r * b + c] = a[i * w + j];
            }
        }
    }

    /// As [`ExpmWork::fix_balance`].
    pub(crate) fn fix_balance(&mut self, a: &[f64]) {
        if let Some(whole) = &mut self.whole {
            return whole.fix_balance(a);
        }
        for block in &mut self.blocks {
            Self::gather(block, a, self.w);
            block.work.fix_balance(&block.a);
        }
    }

    /// As [`ExpmWork::has_fixed_balance`].
    pub(crate) fn has_fixed_balance(&self) -> bool {
        match &self.whole {
            Some(whole) => whole.has_fixed_balance(),
            None => self.blocks.iter().all(|b| b.work.has_fixed_balance()),
        }
    }

    /// As [`ExpmWork::prepare`], block by block.
    ///
    /// # Errors
    /// As [`ExpmWork::prepare`].
    pub(crate) fn prepare(&mut self, a: &[f64], t: f64) -> Result<(), ResponseError> {
        if let Some(whole) = &mut self.whole {
            return whole.prepare(a, t);
        }
        for block in &mut self.blocks {
            Self::gather(block, a, self.w);
            block.work.prepare(&block.a, t)?;
        }
        Ok(())
    }

    /// As [`ExpmWork::prepared_time`].
    pub(crate) fn prepared_time(&self) -> f64 {
        match &self.whole {
            Some(whole) => whole.prepared_time(),
            None => {
                let t = self
                    .blocks
                    .first()
                    .map_or(f64::NAN, |b| b.work.prepared_time());
                let same = self
                    .blocks
                    .iter()
                    .all(|b| b.work.prepared_time().to_bits() == t.to_bits());
                if same {
                    t
                } else {
                    f64::NAN
                }
            }
        }
    }

    /// As [`ExpmWork::expect_applications`], block by block.
    pub(crate) fn expect_applications(&mut self, count: usize) {
        if let Some(whole) = &mut self.whole {
            return whole.expect_applications(count);
        }
        for block in &mut self.blocks {
            block.work.expect_applications(count);
        }
    }

    /// As [`ExpmWork::apply`] (`transpose`: [`ExpmWork::apply_transpose`]), block by block.
    fn act(&mut self, v: &[f64], out: &mut [f64], transpose: bool) -> Result<(), ResponseError> {
        if let Some(whole) = &mut self.whole {
            return if transpose {
                whole.apply_transpose(v, out)
            } else {
                whole.apply(v, out)
            };
        }
        for block in &mut self.blocks {
            for (x, &i) in block.x.iter_mut().zip(&block.states) {
                *x = v[i];
            }
            if transpose {
                block.work.apply_transpose(&block.x, &mut block.y)?;
            } else {
                block.work.apply(&block.x, &mut block.y)?;
            }
            for (&y, &i) in block.y.iter().zip(&block.states) {
                out[i] = y;
            }
        }
        Ok(())
    }

    /// As [`ExpmWork::apply`].
    ///
    /// # Errors
    /// As [`ExpmWork::apply`].
    pub(crate) fn apply(&mut self, v: &[f64], out: &mut [f64]) -> Result<(), ResponseError> {
        self.act(v, out, false)
    }

    /// As [`ExpmWork::apply_transpose`].
    ///
    /// # Errors
    /// As [`ExpmWork::apply_transpose`].
    pub(crate) fn apply_transpose(
        &mut self,
        v: &[f64],
        out: &mut [f64],
    ) -> Result<(), ResponseError> {
        self.act(v, out, true)
    }

    /// As [`ExpmWork::adjoint_frechet`], with only the diagonal blocks of `out` written (the
    /// rest zero): the entries that a direction within the groups sees.
    ///
    /// # Errors
    /// As [`ExpmWork::adjoint_frechet`].
    pub(crate) fn adjoint_frechet(
        &mut self,
        left: &[f64],
        right: &[f64],
        out: &mut [f64],
    ) -> Result<(), ResponseError> {
        if let Some(whole) = &mut self.whole {
            return whole.adjoint_frechet(left, right, out);
        }
        let w = self.w;
        let pairs = left.len() / w;
        out[..w * w].fill(0.0);
        for block in &mut self.blocks {
            let b = block.states.len();
            block.left.clear();
            block.right.clear();
            for p in 0..pairs {
                block
                    .left
                    .extend(block.states.iter().map(|&i| left[p * w + i]));
                block
                    .right
                    .extend(block.states.iter().map(|&i| right[p * w + i]));
            }
            block
                .work
                .adjoint_frechet(&block.left, &block.right, &mut block.out)?;
            for (r, &i) in block.states.iter().enumerate() {
                for (c, &j) in block.states.iter().enumerate() {
                    out[i * w + j] = block.out[r * b + c];
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block-diagonal state matrix (coordinates {0, 2} and {1}) block by block against the
    /// whole: the action, its transpose and the adjoint derivative on the diagonal blocks.
    #[test]
    fn blocks_match_the_whole() {
        let n = 3;
        let w = 2 * n;
        let (f, h) = (
            [4000.0, 0.0, -60.0, 0.0, 900.0, 0.0, -25.0, 0.0, 30.0],
            [50.0, 0.0, -3.0, 0.0, 12.0, 0.0, -2.0, 0.0, 4.0],
        );
        let mut a = vec![0.0; w * w];
        crate::linalg::second_order_state_into(&f, &h, n, &mut a);
        let groups = vec![vec![0, 2], vec![1]];
        let mut blocks = BlockExpm::new(w, &groups);
        let mut whole = BlockExpm::new(w, &[]);
        for e in [&mut blocks, &mut whole] {
            e.fix_balance(&a);
            e.prepare(&a, 0.1).unwrap();
        }
        let v: Vec<f64> = (0..w).map(|i| (i as f64 * 0.7).sin()).collect();
        let (mut x, mut y) = (vec![0.0; w], vec![0.0; w]);
        for transpose in [false, true] {
            blocks.act(&v, &mut x, transpose).unwrap();
            whole.act(&v, &mut y, transpose).unwrap();
            for (p, q) in x.iter().zip(&y) {
                assert!(
                    (p - q).abs() < 1e-13 * (1.0 + q.abs()),
                    "{transpose}: {p} {q}"
                );
            }
        }
        let left: Vec<f64> = (0..2 * w).map(|i| (i as f64 * 0.3).cos()).collect();
        let right: Vec<f64> = (0..2 * w).map(|i| (i as f64 * 1.1).sin()).collect();
        let (mut gb, mut gw) = (vec![0.0; w * w], vec![0.0; w * w]);
        blocks.adjoint_frechet(&left, &right, &mut gb).unwrap();
        whole.adjoint_frechet(&left, &right, &mut gw).unwrap();
        let block_of = |s: usize| if s % n == 1 { 1 } else { 0 };
        let size = gw.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..w {
            for j in 0..w {
                let want = if block_of(i) == block_of(j) {
                    gw[i * w + j]
                } else {
                    0.0
                };
                assert!(
                    (gb[i * w + j] - want).abs() < 1e-12 * size,
                    "({i}, {j}): {} against {want}",
                    gb[i * w + j]
                );
            }
        }
    }
}
