//! The five-point operator kernels: deterministic reductions, apply and residual (with the
//! optional periodic fast direction), the fused red–black sweep, restriction and
//! prolongation, and the `f32` copy of a level.

use super::*;

/// Deterministic parallel dot product.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let partial: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .collect();
    partial.iter().sum()
}

/// Deterministic parallel 2-norm.
pub fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Coefficient storage of a five-point operator (`f64`, or `f32` in the preconditioner).
pub trait Coef: Copy + Send + Sync + Into<f64> + 'static {
    /// Rounds an `f64` coefficient to the storage type.
    fn from_f64(v: f64) -> Self;
}
impl Coef for f64 {
    #[inline]
    fn from_f64(v: f64) -> Self {
        v
    }
}
impl Coef for f32 {
    #[inline]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
}

/// A borrowed five-point operator (row form, see [`Stencil5`]; `periodic`: `x` wraps).
#[derive(Clone, Copy)]
pub struct Op<'a, T: Coef> {
    nx: usize,
    ny: usize,
    periodic: bool,
    diag: &'a [T],
    w: &'a [T],
    e: &'a [T],
    s: &'a [T],
    n: &'a [T],
}

impl<'a, T: Coef> Op<'a, T> {
    /// `A x` at cell `(i, j)`.
    #[inline(always)]
    pub(super) fn row_dot<const P: bool>(&self, x: &[f64], i: usize, j: usize) -> f64 {
        let (nx, ny) = (self.nx, self.ny);
        let k = j * nx + i;
        let mut v = self.diag[k].into() * x[k];
        if i > 0 {
            v += self.w[k].into() * x[k - 1];
        } else if P {
            v += self.w[k].into() * x[k + nx - 1];
        }
        if i + 1 < nx {
            v += self.e[k].into() * x[k + 1];
        } else if P {
            v += self.e[k].into() * x[k + 1 - nx];
        }
        if j > 0 {
            v += self.s[k].into() * x[k - nx];
        }
        if j + 1 < ny {
            v += self.n[k].into() * x[k + nx];
        }
        v
    }

    /// `y = A x`.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        if self.periodic {
            self.apply_p::<true>(x, y)
        } else {
            self.apply_p::<false>(x, y)
        }
    }

    fn apply_p<const P: bool>(&self, x: &[f64], y: &mut [f64]) {
        let nx = self.nx;
        y.par_chunks_mut(nx).enumerate().for_each(|(j, yr)| {
            for (i, v) in yr.iter_mut().enumerate() {
                *v = self.row_dot::<P>(x, i, j);
            }
        });
    }

    /// `r = b - A x`.
    pub fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        if self.periodic {
            self.residual_p::<true>(b, x, r)
        } else {
            self.residual_p::<false>(b, x, r)
        }
    }

    fn residual_p<const P: bool>(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        let nx = self.nx;
        r.par_chunks_mut(nx).enumerate().for_each(|(j, rr)| {
            for (i, v) in rr.iter_mut().enumerate() {
                *v = b[j * nx + i] - self.row_dot::<P>(x, i, j);
            }
        });
    }

    /// Sum of the residual `b - A x` over each 2×2 block: the coarse right-hand side.
    ///
    /// `live`: `Some(c)` when only the cells of colour `c` (`(i + j) % 2 == c`) can have
    /// a non-zero residual, because the other colour was the last one relaxed by a
    /// red–black sweep ([`Op::rbgs`] leaves its residual zero up to rounding): only the
    /// two cells of that colour in each block are evaluated, half the work.
    pub(super) fn restrict_residual(&self, b: &[f64], x: &[f64], rc: &mut [f64], live: Option<usize>) {
        // (the blocks need an even row: a periodic one keeps its colouring across the seam)
        match (self.periodic, live) {
            (true, None) => self.restrict_residual_p::<true, 2>(b, x, rc),
            (true, Some(c)) if c % 2 == 0 => self.restrict_residual_p::<true, 0>(b, x, rc),
            (true, Some(_)) => self.restrict_residual_p::<true, 1>(b, x, rc),
            (false, None) => self.restrict_residual_p::<false, 2>(b, x, rc),
            (false, Some(c)) if c % 2 == 0 => self.restrict_residual_p::<false, 0>(b, x, rc),
            (false, Some(_)) => self.restrict_residual_p::<false, 1>(b, x, rc),
        }
    }

    /// [`Op::restrict_residual`] with the live colour `C` (0 or 1; 2: both).
    fn restrict_residual_p<const P: bool, const C: u8>(&self, b: &[f64], x: &[f64], rc: &mut [f64]) {
        let nx = self.nx;
        let cnx = nx / 2;
        rc.par_chunks_mut(cnx).enumerate().for_each(|(jc, row)| {
            for (ic, v) in row.iter_mut().enumerate() {
                *v = self.block_residual::<P, C>(b, x, ic, jc);
            }
        });
    }

    /// The residual `b - A x` summed over the cells of colour `C` (2: all four) of the
    /// 2×2 block of coarse cell `(ic, jc)`.
    #[inline(always)]
    fn block_residual<const P: bool, const C: u8>(&self, b: &[f64], x: &[f64], ic: usize, jc: usize) -> f64 {
        let nx = self.nx;
        let (i, j) = (2 * ic, 2 * jc);
        let k = j * nx + i;
        let r = |i: usize, j: usize| self.row_dot::<P>(x, i, j);
        // colour 0: (i, j) and (i + 1, j + 1); colour 1: the other two
        match C {
            0 => b[k] + b[k + nx + 1] - r(i, j) - r(i + 1, j + 1),
            1 => b[k + 1] + b[k + nx] - r(i + 1, j) - r(i, j + 1),
            _ => b[k] + b[k + 1] + b[k + nx] + b[k + nx + 1] - r(i, j) - r(i + 1, j) - r(i, j + 1) - r(i + 1, j + 1),
        }
    }

    /// The coarse right-hand side `rc` of [`Op::restrict_residual`] recomputed from all
    /// four cells on the 2×2 blocks that meet the box `[i0, i1) x [j0, j1)` grown by one
    /// cell (the cells a local relaxation of the box changed, and their neighbours):
    /// after a red–black sweep and a relaxation of the box, `rc` is then exact.
    /// Overwriting makes overlapping boxes harmless.
    pub(super) fn restrict_residual_box(&self, b: &[f64], x: &[f64], rc: &mut [f64], bx: (usize, usize, usize, usize)) {
        if self.periodic {
            self.restrict_residual_box_p::<true>(b, x, rc, bx)
        } else {
            self.restrict_residual_box_p::<false>(b, x, rc, bx)
        }
    }

    fn restrict_residual_box_p<const P: bool>(
        &self,
        b: &[f64],
        x: &[f64],
        rc: &mut [f64],
        bx: (usize, usize, usize, usize),
    ) {
        let cnx = self.nx / 2;
        let (ics, jcs) = box_blocks(bx, self.nx, self.ny, P);
        for jc in jcs {
            for ic in ics.clone() {
                rc[jc * cnx + ic] = self.block_residual::<P, 2>(b, x, ic, jc);
            }
        }
    }

    /// `||b - A x||₂`, over the cells of colour `c` only when `live` is `Some(c)` (see
    /// [`Op::restrict_residual`]); rows summed in order (independent of the threads).
    pub(super) fn residual_norm(&self, b: &[f64], x: &[f64], live: Option<usize>) -> f64 {
        if self.periodic {
            self.residual_norm_p::<true>(b, x, live)
        } else {
            self.residual_norm_p::<false>(b, x, live)
        }
    }

    fn residual_norm_p<const P: bool>(&self, b: &[f64], x: &[f64], live: Option<usize>) -> f64 {
        let nx = self.nx;
        // an odd periodic row breaks the colouring at its seam
        let live = live.filter(|_| !P || nx % 2 == 0);
        let rows: Vec<f64> = (0..self.ny)
            .into_par_iter()
            .map(|j| {
                let (first, step) = match live {
                    Some(c) => ((j + c) % 2, 2),
                    None => (0, 1),
                };
                (first..nx)
                    .step_by(step)
                    .map(|i| {
                        let r = b[j * nx + i] - self.row_dot::<P>(x, i, j);
                        r * r
                    })
                    .sum::<f64>()
            })
            .collect();
        rows.iter().sum::<f64>().sqrt()
    }

    /// Gauss–Seidel update of the cells of one colour (`(i + j) % 2 == color`) in row `j`
    /// (periodic rows of even length keep the colouring across the seam; an odd one only
    /// reads a cell of its own row updated in the same call, on the same thread).
    ///
    /// # Safety
    /// `x` must point to `nx * ny` values, and no other thread may write row `j` or
    /// the other-colour cells of rows `j - 1 ..= j + 1` meanwhile.
    #[inline]
    unsafe fn gs_row<const P: bool>(&self, b: &[f64], x: *mut f64, j: usize, color: usize) {
        let (nx, ny) = (self.nx, self.ny);
        let o = j * nx;
        let mut i = (j + color) % 2;
        while i < nx {
            let k = o + i;
            let mut v = b[k];
            if i > 0 {
                v -= self.w[k].into() * *x.add(k - 1);
            } else if P {
                v -= self.w[k].into() * *x.add(k + nx - 1);
            }
            if i + 1 < nx {
                v -= self.e[k].into() * *x.add(k + 1);
            } else if P {
                v -= self.e[k].into() * *x.add(k + 1 - nx);
            }
            if j > 0 {
                v -= self.s[k].into() * *x.add(k - nx);
            }
            if j + 1 < ny {
                v -= self.n[k].into() * *x.add(k + nx);
            }
            *x.add(k) = v / self.diag[k].into();
            i += 2;
        }
    }

    /// One red–black Gauss–Seidel sweep (first colour 0 then 1; `reverse` swaps them),
    /// fused into a single pass over memory: inside each block of rows, the second
    /// colour of row `j - 1` is updated right after the first colour of row `j`, and the
    /// two block-edge rows of the second colour are finished after all blocks. The
    /// result is exactly that of the two-pass sweep (each colour only reads the other),
    /// whatever the blocking or the number of threads.
    pub(super) fn rbgs(&self, b: &[f64], x: &mut [f64], reverse: bool) {
        if self.periodic {
            self.rbgs_p::<true>(b, x, reverse)
        } else {
            self.rbgs_p::<false>(b, x, reverse)
        }
    }

    fn rbgs_p<const P: bool>(&self, b: &[f64], x: &mut [f64], reverse: bool) {
        let ny = self.ny;
        let (c0, c1) = if reverse { (1, 0) } else { (0, 1) };
        let nblocks = ny.div_ceil(BLOCK);
        let ptr = SyncPtr(x.as_mut_ptr());
        (0..nblocks).into_par_iter().for_each(|blk| {
            let p = ptr;
            let (j0, j1) = (blk * BLOCK, ((blk + 1) * BLOCK).min(ny));
            for j in j0..j1 {
                // SAFETY: this task owns rows j0..j1 for colour c0 and rows j0+1..j1-1
                // for colour c1; the c1 cells of its edge rows (read by neighbours' c0
                // updates) are written only in the second phase below.
                unsafe {
                    self.gs_row::<P>(b, p.0, j, c0);
                    if j >= j0 + 2 {
                        self.gs_row::<P>(b, p.0, j - 1, c1);
                    }
                }
            }
        });
        (0..nblocks).into_par_iter().for_each(|blk| {
            let p = ptr;
            let (j0, j1) = (blk * BLOCK, ((blk + 1) * BLOCK).min(ny));
            // SAFETY: every c0 cell is final; the rows written here are distinct.
            unsafe {
                self.gs_row::<P>(b, p.0, j0, c1);
                if j1 - 1 > j0 {
                    self.gs_row::<P>(b, p.0, j1 - 1, c1);
                }
            }
        });
    }

    /// Lexicographic Gauss–Seidel over the cells of the box `[i0, i1) x [j0, j1)`
    /// (local relaxation near a singular point; backwards when `reverse`).
    pub(super) fn gs_box(&self, b: &[f64], x: &mut [f64], bx: (usize, usize, usize, usize), reverse: bool) {
        let (i0, i1, j0, j1) = bx;
        let nx = self.nx;
        let mut cell = |i: usize, j: usize| {
            let k = j * nx + i;
            let ax = if self.periodic { self.row_dot::<true>(x, i, j) } else { self.row_dot::<false>(x, i, j) };
            x[k] += (b[k] - ax) / self.diag[k].into();
        };
        if reverse {
            for j in (j0..j1).rev() {
                for i in (i0..i1).rev() {
                    cell(i, j);
                }
            }
        } else {
            for j in j0..j1 {
                for i in i0..i1 {
                    cell(i, j);
                }
            }
        }
    }

    /// Reference two-pass red–black sweep (tests only).
    #[cfg(test)]
    pub(super) fn rbgs_two_pass(&self, b: &[f64], x: &mut [f64], reverse: bool) {
        let (c0, c1) = if reverse { (1, 0) } else { (0, 1) };
        for c in [c0, c1] {
            for j in 0..self.ny {
                // SAFETY: single-threaded.
                unsafe {
                    if self.periodic {
                        self.gs_row::<true>(b, x.as_mut_ptr(), j, c)
                    } else {
                        self.gs_row::<false>(b, x.as_mut_ptr(), j, c)
                    }
                };
            }
        }
    }
}

/// The coarse blocks (ranges of `ic`, `jc`) that [`Op::restrict_residual_box`]
/// recomputes for the box `bx` on an `nx x ny` level: those meeting the box grown by one
/// cell, every block of its rows if it touches a periodic seam (the neighbours across
/// it change too).
pub(super) fn box_blocks(
    bx: (usize, usize, usize, usize),
    nx: usize,
    ny: usize,
    periodic: bool,
) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
    let (i0, i1) =
        if periodic && (bx.0 == 0 || bx.1 >= nx) { (0, nx) } else { (bx.0.saturating_sub(1), (bx.1 + 1).min(nx)) };
    let (j0, j1) = (bx.2.saturating_sub(1), (bx.3 + 1).min(ny));
    (i0 / 2..i1.div_ceil(2), j0 / 2..j1.div_ceil(2))
}

impl Stencil5 {
    /// Adds `c` to every diagonal entry.
    pub fn add_to_diagonal(&mut self, c: f64) {
        if c != 0.0 {
            self.diag.par_iter_mut().for_each(|d| *d += c);
        }
    }

    /// The operator as a borrowed [`Op`].
    pub fn op(&self) -> Op<'_, f64> {
        Op {
            nx: self.nx,
            ny: self.ny,
            periodic: self.periodic_x,
            diag: &self.diag,
            w: &self.w,
            e: &self.e,
            s: &self.s,
            n: &self.n,
        }
    }

    /// `y = A x`.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.op().apply(x, y)
    }

    /// `r = b - A x`.
    pub fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        self.op().residual(b, x, r)
    }
}

/// A five-point operator with coefficients rounded to `f32` (the preconditioner's).
pub(super) struct Stencil32 {
    pub(super) nx: usize,
    pub(super) ny: usize,
    pub(super) periodic: bool,
    pub(super) c: [Vec<f32>; 5],
}

impl Stencil32 {
    pub(super) fn new(a: &Stencil5) -> Self {
        let conv = |v: &Vec<f64>| v.par_iter().map(|&x| f32::from_f64(x)).collect::<Vec<f32>>();
        Stencil32 {
            nx: a.nx,
            ny: a.ny,
            periodic: a.periodic_x,
            c: [conv(&a.diag), conv(&a.w), conv(&a.e), conv(&a.s), conv(&a.n)],
        }
    }
    /// The level's shape without coefficients (the fine level until
    /// [`Hierarchy`]'s residual-tolerance path needs its `f32` copy).
    pub(super) fn shape_of(a: &Stencil5) -> Self {
        Stencil32 { nx: a.nx, ny: a.ny, periodic: a.periodic_x, c: Default::default() }
    }
    /// Whether the coefficients are there (see [`Stencil32::shape_of`]).
    pub(super) fn has_coefficients(&self) -> bool {
        self.c[0].len() == self.len()
    }
    pub(super) fn op(&self) -> Op<'_, f32> {
        Op {
            nx: self.nx,
            ny: self.ny,
            periodic: self.periodic,
            diag: &self.c[0],
            w: &self.c[1],
            e: &self.c[2],
            s: &self.c[3],
            n: &self.c[4],
        }
    }
    pub(super) fn len(&self) -> usize {
        self.nx * self.ny
    }
}
