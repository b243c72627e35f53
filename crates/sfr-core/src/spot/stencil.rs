//! The five-point operator in row form ([`Stencil5`]) and its compressed-column form
//! ([`SparseSystem`]).

/// A five-point operator in row form on an `nx x ny` grid: row `k` reads
/// `diag[k] x[k] + w[k] x[k-1] + e[k] x[k+1] + s[k] x[k-nx] + n[k] x[k+nx]`
/// (coefficients towards missing neighbours are zero), with its right-hand side.
/// With `periodic_x` the fast direction wraps: `w` of the first cell of a row couples
/// it to the last cell of that row, `e` of the last cell to the first (a tensor grid
/// periodic in `t`, [`crate::polar`], stores its cells `t` fast in exactly this form).
#[derive(Debug, Clone, PartialEq)]
pub struct Stencil5 {
    /// Cells along `x` (the fast index).
    pub nx: usize,
    /// Cells along `y`.
    pub ny: usize,
    /// Whether `x` is periodic (row ends coupled through `w` and `e`).
    pub periodic_x: bool,
    /// Diagonal.
    pub diag: Vec<f64>,
    /// West neighbour coefficient.
    pub w: Vec<f64>,
    /// East neighbour coefficient.
    pub e: Vec<f64>,
    /// South neighbour coefficient.
    pub s: Vec<f64>,
    /// North neighbour coefficient.
    pub n: Vec<f64>,
    /// Right-hand side.
    pub rhs: Vec<f64>,
}

impl Stencil5 {
    /// All-zero stencil (not periodic).
    pub fn zeros(nx: usize, ny: usize) -> Self {
        // six fresh zeroed allocations (not clones of one): the pages are then first
        // touched by the parallel assembly, not copied serially here
        let z = || vec![0.0; nx * ny];
        Stencil5 { nx, ny, periodic_x: false, diag: z(), w: z(), e: z(), s: z(), n: z(), rhs: z() }
    }

    /// All-zero stencil periodic in `x` (at least 2 cells along `x`).
    pub fn zeros_periodic(nx: usize, ny: usize) -> Self {
        Stencil5 { periodic_x: true, ..Self::zeros(nx, ny) }
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// True for an empty grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The same operator in compressed-column form (rows ascending in each column).
    pub fn to_csc(&self) -> SparseSystem {
        if self.periodic_x {
            return self.to_csc_periodic();
        }
        let (nx, ny) = (self.nx, self.ny);
        let n = self.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(5 * n);
        let mut values = Vec::with_capacity(5 * n);
        col_ptr.push(0);
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                // column k: rows S (its north coefficient), W (east), k, E (west), N (south)
                if j > 0 {
                    row_idx.push(k - nx);
                    values.push(self.n[k - nx]);
                }
                if i > 0 {
                    row_idx.push(k - 1);
                    values.push(self.e[k - 1]);
                }
                row_idx.push(k);
                values.push(self.diag[k]);
                if i + 1 < nx {
                    row_idx.push(k + 1);
                    values.push(self.w[k + 1]);
                }
                if j + 1 < ny {
                    row_idx.push(k + nx);
                    values.push(self.s[k + nx]);
                }
                col_ptr.push(row_idx.len());
            }
        }
        SparseSystem { n, col_ptr, row_idx, values, rhs: self.rhs.clone() }
    }

    /// [`Self::to_csc`] of a stencil periodic in `x`: the wrap entries are sorted in,
    /// and entries of one row summed (with `nx = 2`, `w` and `e` couple the same cells).
    fn to_csc_periodic(&self) -> SparseSystem {
        let (nx, ny) = (self.nx, self.ny);
        let n = self.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(5 * n);
        let mut values = Vec::with_capacity(5 * n);
        col_ptr.push(0);
        let mut col: Vec<(usize, f64)> = Vec::with_capacity(5);
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                let o = j * nx;
                col.clear();
                // column k: the rows whose stencil reaches cell k
                if j > 0 {
                    col.push((k - nx, self.n[k - nx]));
                }
                col.push((k, self.diag[k]));
                // the west neighbour (wrapping) reaches k through its e coefficient
                let west = o + (i + nx - 1) % nx;
                col.push((west, self.e[west]));
                let east = o + (i + 1) % nx;
                col.push((east, self.w[east]));
                if j + 1 < ny {
                    col.push((k + nx, self.s[k + nx]));
                }
                col.sort_by_key(|e| e.0);
                let start = row_idx.len();
                for &(r, v) in &col {
                    if row_idx.len() > start && row_idx.last() == Some(&r) {
                        if let Some(x) = values.last_mut() {
                            *x += v;
                        }
                    } else {
                        row_idx.push(r);
                        values.push(v);
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        SparseSystem { n, col_ptr, row_idx, values, rhs: self.rhs.clone() }
    }
}

/// A square sparse system in compressed-column form, `A rho = b`.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseSystem {
    /// Order of the system.
    pub n: usize,
    /// Column pointers (`n + 1`).
    pub col_ptr: Vec<usize>,
    /// Row indices, ascending within each column.
    pub row_idx: Vec<usize>,
    /// Values.
    pub values: Vec<f64>,
    /// Right-hand side.
    pub rhs: Vec<f64>,
}

impl SparseSystem {
    /// `A x`.
    pub fn matvec(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        for (c, xc) in x.iter().enumerate().take(self.n) {
            for p in self.col_ptr[c]..self.col_ptr[c + 1] {
                y[self.row_idx[p]] += self.values[p] * xc;
            }
        }
        y
    }

    /// `||A x - b||_2 / ||b||_2` (or the absolute norm if `b = 0`).
    pub fn relative_residual(&self, x: &[f64]) -> f64 {
        let ax = self.matvec(x);
        let r: f64 = ax.iter().zip(&self.rhs).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        let b: f64 = self.rhs.iter().map(|b| b * b).sum::<f64>().sqrt();
        if b > 0.0 {
            r / b
        } else {
            r
        }
    }
}
