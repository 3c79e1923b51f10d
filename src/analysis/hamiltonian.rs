//! Van Loan's square-reduced method: the eigenvalues of a real Hamiltonian matrix from a
//! half-size eigenproblem.
//!
//! # The method
//! A real `2n x 2n` matrix `W` is Hamiltonian when `J W` is symmetric (`J = [[0, I], [-I, 0]]`),
//! i.e. `W = [[A, G], [Q, -A^T]]` with `G` and `Q` symmetric. Its spectrum is symmetric under
//! `lambda -> -lambda` (and conjugation). Its square
//!
//! ```text
//! W^2 = [[X, Y], [Z, X^T]],   X = A^2 + G Q,   Y = A G - (A G)^T,   Z = Q A - (Q A)^T
//! ```
//!
//! is skew-Hamiltonian (`Y`, `Z` skew-symmetric), with the eigenvalues `mu = lambda^2`, each
//! twice. C. F. Van Loan ("A symplectic method for approximating all the eigenvalues of a
//! Hamiltonian matrix", Linear Algebra Appl. 61 (1984) 233-251) reduces `W^2` by orthogonal
//! symplectic similarities `U = [[U1, U2], [-U2, U1]]` to the Paige-Van Loan (PVL) form
//!
//! ```text
//! U^T W^2 U = [[X', Y'], [0, X'^T]],   X' upper Hessenberg (n x n),
//! ```
//!
//! column by column (Benner, Kressner and Mehrmann, "Skew-Hamiltonian and Hamiltonian eigenvalue
//! problems: theory, algorithms and applications", 2005, section 4.1): for column `j`, a
//! Householder reflector `diag(P, P)` annihilates `Z[j+2.., j]`, a symplectic Givens rotation
//! between coordinates `j+1` and `n+j+1` annihilates `Z[j+1, j]` against `X[j+1, j]`, and a
//! second reflector `diag(P', P')` annihilates `X[j+2.., j]`. Column `j` of `Z` is then zero,
//! and so is its row, `Z` staying skew-symmetric. The eigenvalues `mu` of `X'` (the
//! double-shift QR iteration of [`crate::analysis::schur`], order `n` instead of `2n`) give
//! `lambda = +-sqrt(mu)`: the computed spectrum is exactly symmetric, a negative real `mu` is a
//! pair on the imaginary axis exactly, a positive one a real pair, and a complex pair of `mu` a
//! quartet.
//!
//! # Cost
//! Forming `W^2` takes four products of order `n` (`8 n^3` flops), the PVL reduction about
//! `40/3 n^3` (these plain loops about `17 n^3`), the QR iteration on `X'` an eighth of that on
//! a `2n x 2n` Hessenberg matrix, and the condition numbers of [`judge`] `~ n^3 / 3` complex.
//! Measured (instructions by callgrind, test profile, b = 0.3, k = 20, 100, 300): at N = 64 the
//! dense solve of a map cell ([`crate::boundary::KLine::spectrum`]: balancing, faer's Hessenberg
//! reduction, `dlahqr` of order 128) 42.8 M a cell, [`judge`] 21.6 M (PVL 9.1 M, QR of order 64
//! with the whole `T` 7.0 M, condition numbers 2.2 M, `W^2` 2.1 M): 1.98 times fewer; at N = 32
//! 8.1 M against 4.0 M, at N = 16 1.25 M against 0.83 M. The QR sweeps shrink about fourfold
//! (31 M to 7 M), but the PVL reduction of `W^2` costs what the Hessenberg reduction of `A'`
//! does, and `W^2` and the error bounds come on top, so the whole solve gains about 2, not 8.
//!
//! # Accuracy
//! Every step is an orthogonal similarity of the rounded `W^2`, so the computed `mu` are the
//! exact eigenvalues of a matrix within `~ n eps |W|_F^2` of `W^2` (forming the products errs by
//! that much; `|W^2|_F` itself may be far smaller): a simple `mu_i` is accurate to `~ n eps
//! |W|_F^2 / s_i`, `s_i` its reciprocal condition number in the Schur form of `X'`
//! (`eigenvalue_conditions`, LAPACK's `dtrsna`), so `lambda = sqrt(mu)` to `~ n eps |W|_F^2 /
//! (2 s_i |lambda|)`, against `~ n eps |W|` for a backward-stable solve of `W` itself: the two
//! agree for `|lambda| ~ |W|`, and the half-size one loses a factor `|W| / |lambda|` for the
//! small eigenvalues, which for long chains are the slow modes that decide stability (at N = 64,
//! `|W|_F ~ 400-800` while the slowest `|mu|` are `~1e-4`). Measured against the general Schur
//! form of `W` (`tests::squared_eigenvalues_match_the_general_schur`, N = 4..64 and random
//! matrices) the error is at most 0.12 of the bound with [`ERROR_FACTOR`] (N = 64, k = 5), i.e.
//! about `1.2 n eps |W|_F^2 / s_i`.
//!
//! # Balancing
//! A symplectic diagonal similarity `diag(D, D^-1)` keeps `W` Hamiltonian (`A -> D^-1 A D`,
//! `G -> D^-1 G D^-1`, `Q -> D Q D`). Scaling `q_i` by `f` multiplies column `i` of `W` by `f`
//! and row `i` by `1 / f`, and with them row `n + i` and column `n + i` the other way (for a
//! Hamiltonian `W` the norm of row `i` is that of column `n + i`), except the two entries that
//! couple `q_i` with `p_i`, `Q_ii` and `G_ii`, which scale by `f^2` and `f^-2`: `f` (a power of
//! two, exact) minimises the sum of the norms of column and row `i` so counted, coordinate by
//! coordinate until no step gains 5 % (Parlett and Reinsch's iteration, made symplectic as in
//! P. Benner, "Symplectic balancing of Hamiltonian matrices", SIAM J. Sci. Comput. 22 (2000)).
//!
//! # The verdict
//! [`judge`] gives a verdict only where every decision it rests on holds by
//! [`DECISION_MARGIN`] times the error bounds of the eigenvalues involved: each `mu` is farther
//! from 0 than that (so its sign, on the axis or real, is certain), each complex `mu` has an
//! imaginary part beyond it (a quartet, not two pairs on the axis about to collide: the Krein
//! collision), and every two `mu` are farther apart than the sum of theirs (two real `mu`
//! cannot be a complex pair split onto the real line by rounding). One real `mu` may lie within
//! its bound of 0 (a divergence onset: a simple `mu` through 0, however defective `lambda = 0`
//! is) if it is resolved from all others; its sign is then the one the certified sign of `det
//! A' = prod(-mu)` ([`stability::StaticStiffness`]) leaves it, and if that makes it a real pair
//! its growth rate is rounding, so the cell is left to the dense test unless a clear
//! instability outgrows it. Otherwise the parity of the real pairs must equal the certified
//! sign. Unstable eigenvalues must be clear for the dense test too: their growth rate beyond
//! [`GROWTH_MARGIN`] times the largest the dense test's pair tolerance could call zero, or the
//! eigenvalue alone (its mirror image and every other eigenvalue beyond twice the dense test's
//! cluster radius), never in a group of three within that radius, and its kind as the dense
//! test reads it ([`dense_kind_is_real`]: a quartet with an imaginary part below half the
//! cluster radius is a divergence to it). The free chain (`k = 0`) is never judged: its
//! spectrum is so far from normal that first-order bounds fail there (at N = 16, b = 0.15 the
//! fastest growth is 1.0050 + 0.021i by the dense test of `A'`, 1.0257 + 0.027i by the general
//! Schur form of the similar `J H` and a real 1.0079 by this method).
//!
//! Where the verdict is given, its unstable eigenvalues that may grow fastest (within their
//! error bounds) would have to be refined (inverse iteration, as the map's walks do) before
//! their growth rate could stand for the dense solve's.
//!
//! # Why the maps do not use it
//! It was tried as the first solve of every dense anchor of `map::ColumnSweep` (falling back to
//! the general Schur form where it gives no verdict, refining the fastest eigenvalues), with
//! every swept map equal to the dense one. The map's dense cells lie mostly about the changes
//! of its unstable spectrum (onsets, Krein collisions), where `|lambda|` is small or two `mu`
//! nearly meet, which is where the bounds above are widest: on the benchmark's grids (`b` in
//! [0.01, 1.5], `k` from 0) it decided 424 of the 466 dense cells at N = 16 (64 x 64 cells;
//! the rest are the `k = 0` row), 150 of 171 at N = 32 (32 x 32) and 123 of 176 at N = 64
//! (32 x 32; the others had a `mu` within its bound of 0 or of another, an imaginary part
//! within its bound, or a growth rate too small). A refused cell pays for both solves, so the
//! whole maps took natively (callgrind, instructions, test profile) 0.1 % more at N = 16, 13 %
//! fewer at N = 32 and 3 % fewer at N = 64, where the dense cells are ~45 % of the map and the
//! walks' inverse iterations ~47 %; in WebAssembly (the page; CPU time of the main thread in
//! Node, median of two processes, load 3-4 on 2 cores) 12 % more at N = 16 (256 x 256, 1.28 s
//! to 1.44 s), 8 % fewer at N = 32 (64 x 64, 0.60 s to 0.55 s) and 21 % more at N = 64 (32 x
//! 32, 0.85 s to 1.03 s; 128 x 128, 7.4 s to 8.6 s): the plain loops of the PVL reduction and
//! the unblocked products of `W^2` lose there what the smaller QR iteration gains. Even with
//! every dense cell decided, a solve twice as cheap takes at most ~0.35 s of the ~0.7 s that
//! dense cells cost in the N = 64 map (0.98 s in WebAssembly), short of the 0.48 s of the 10x
//! numpy target. The module stays as an independent check of the dense verdict
//! (`tests::judgements_equal_the_dense_verdict`).

use super::schur;
use super::stability;

/// Parlett-Reinsch sweeps of [`Hamiltonian::balance`] at most.
const BALANCE_SWEEPS: usize = 40;

/// A real Hamiltonian matrix `[[A, G], [Q, -A^T]]` of order `2n` by its blocks (column-major,
/// order `n`; `G` and `Q` symmetric).
#[derive(Debug, Clone)]
pub(crate) struct Hamiltonian {
    pub n: usize,
    pub a: Vec<f64>,
    pub g: Vec<f64>,
    pub q: Vec<f64>,
}

/// The eigenvalues `mu` of `W^2` (one of each double pair: `n` of them) and the real Schur
/// form of the PVL block `X'` they were read from.
#[derive(Debug, Clone)]
pub(crate) struct SquaredSpectrum {
    /// Real parts of `mu`, in the order of the diagonal of `T`.
    pub re: Vec<f64>,
    /// Imaginary parts of `mu` (a complex pair in two consecutive places, positive first).
    pub im: Vec<f64>,
    /// `|W|_F` after balancing.
    pub norm: f64,
    /// The reciprocal condition numbers of the `mu` in `T` (`eigenvalue_conditions`).
    pub conditions: Vec<f64>,
}

impl Hamiltonian {
    /// The blocks of the Hamiltonian matrix `J H` (`J` canonical in the coordinates
    /// `(q, p)`: `q_dot = dE/dp`), `H` symmetric of order `2n` given column-major with the
    /// index lists `qi`, `pi` of its `q` and `p` coordinates: `A = H_pq`, `G = H_pp`,
    /// `Q = -H_qq`.
    pub fn from_hessian(h: &[f64], dim: usize, qi: &[usize], pi: &[usize]) -> Self {
        let n = qi.len();
        assert_eq!(pi.len(), n);
        assert_eq!(dim, 2 * n);
        let at = |r: usize, c: usize| h[r + c * dim];
        let mut a = vec![0.0; n * n];
        let mut g = vec![0.0; n * n];
        let mut q = vec![0.0; n * n];
        for c in 0..n {
            for r in 0..n {
                a[r + c * n] = at(pi[r], qi[c]);
                g[r + c * n] = at(pi[r], pi[c]);
                q[r + c * n] = -at(qi[r], qi[c]);
            }
        }
        Hamiltonian { n, a, g, q }
    }

    /// The whole `2n x 2n` matrix, column-major (for tests).
    #[cfg(test)]
    pub fn dense(&self) -> Vec<f64> {
        let n = self.n;
        let m = 2 * n;
        let mut w = vec![0.0; m * m];
        for c in 0..n {
            for r in 0..n {
                w[r + c * m] = self.a[r + c * n];
                w[r + (c + n) * m] = self.g[r + c * n];
                w[r + n + c * m] = self.q[r + c * n];
                w[r + n + (c + n) * m] = -self.a[c + r * n];
            }
        }
        w
    }

    /// Symplectic balancing in place (module docs): `A -> D^-1 A D`, `G -> D^-1 G D^-1`,
    /// `Q -> D Q D` with `D` a diagonal of powers of two (exact).
    pub fn balance(&mut self) {
        let n = self.n;
        let mut converged = false;
        let mut sweeps = 0;
        while !converged && sweeps < BALANCE_SWEEPS {
            converged = true;
            sweeps += 1;
            for i in 0..n {
                // Column i of W: A[:, i] (off the diagonal) and Q[:, i]; row i: A[i, :] (off
                // the diagonal) and G[i, :] (G, Q symmetric: their rows are their columns).
                // Scaling q_i by f multiplies the column by f but Q[i, i] (the entry W[n+i, i])
                // by f^2, and divides the row by f but G[i, i] (W[i, n+i]) by f^2.
                let (mut c, mut r) = (0.0, 0.0);
                for l in 0..n {
                    if l != i {
                        c += self.a[l + i * n] * self.a[l + i * n]
                            + self.q[l + i * n] * self.q[l + i * n];
                        r += self.a[i + l * n] * self.a[i + l * n]
                            + self.g[l + i * n] * self.g[l + i * n];
                    }
                }
                let qd = self.q[i + i * n] * self.q[i + i * n];
                let gd = self.g[i + i * n] * self.g[i + i * n];
                let total = |f: f64| {
                    let f2 = f * f;
                    (c * f2 + qd * f2 * f2).sqrt() + (r / f2 + gd / (f2 * f2)).sqrt()
                };
                let start = total(1.0);
                if start == 0.0 || !start.is_finite() {
                    continue;
                }
                let mut f = 1.0;
                let mut best = start;
                for step in [2.0, 0.5] {
                    loop {
                        let v = total(f * step);
                        if v < best {
                            best = v;
                            f *= step;
                        } else {
                            break;
                        }
                    }
                }
                if best < 0.95 * start {
                    converged = false;
                    // q_i scaled by f: column i of A and Q, row i of Q times f; row i of A
                    // and G, column i of G divided by f.
                    for l in 0..n {
                        self.a[l + i * n] *= f;
                        self.a[i + l * n] /= f;
                        self.q[l + i * n] *= f;
                        self.q[i + l * n] *= f;
                        self.g[l + i * n] /= f;
                        self.g[i + l * n] /= f;
                    }
                }
            }
        }
    }

    /// `|W|_F`.
    pub fn norm(&self) -> f64 {
        let s = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
        (2.0 * s(&self.a) + s(&self.g) + s(&self.q)).sqrt()
    }

    /// The blocks `(X, Y, Z)` of `W^2` (module docs), column-major.
    pub fn square(&self) -> SkewHamiltonian {
        let n = self.n;
        let mm = |x: &[f64], y: &[f64]| {
            let mut out = faer::Mat::<f64>::zeros(n, n);
            let xm = faer::MatRef::from_column_major_slice(x, n, n);
            let ym = faer::MatRef::from_column_major_slice(y, n, n);
            faer::linalg::matmul::matmul(
                out.as_mut(),
                faer::Accum::Replace,
                xm,
                ym,
                1.0,
                faer::Par::Seq,
            );
            out
        };
        let aa = mm(&self.a, &self.a);
        let gq = mm(&self.g, &self.q);
        let ag = mm(&self.a, &self.g);
        let qa = mm(&self.q, &self.a);
        let mut x = vec![0.0; n * n];
        let mut y = vec![0.0; n * n];
        let mut z = vec![0.0; n * n];
        for c in 0..n {
            for r in 0..n {
                x[r + c * n] = aa[(r, c)] + gq[(r, c)];
                y[r + c * n] = ag[(r, c)] - ag[(c, r)];
                z[r + c * n] = qa[(r, c)] - qa[(c, r)];
            }
        }
        SkewHamiltonian { n, x, y, z }
    }

    /// The eigenvalues `mu = lambda^2` of `W` by the square-reduced method (balancing, `W^2`,
    /// PVL, QR on `X'` with the whole `T`), with at most `max_sweeps` QR sweeps; `None` when
    /// the cap is reached or a value is not finite.
    pub fn squared_eigenvalues(mut self, max_sweeps: usize) -> Option<SquaredSpectrum> {
        if !(self.a.iter().chain(&self.g).chain(&self.q)).all(|v| v.is_finite()) {
            return None;
        }
        self.balance();
        let norm = self.norm();
        let mut s = self.square();
        s.reduce_pvl(None);
        let n = s.n;
        let schur = schur::hessenberg_schur(s.x, n, max_sweeps, true)?;
        let conditions = eigenvalue_conditions(&schur.t, n, &schur.wr, &schur.wi);
        Some(SquaredSpectrum {
            re: schur.wr,
            im: schur.wi,
            norm,
            conditions,
        })
    }
}

/// A skew-Hamiltonian matrix `[[X, Y], [Z, X^T]]` (`Y`, `Z` skew-symmetric) by its blocks.
#[derive(Debug, Clone)]
pub(crate) struct SkewHamiltonian {
    pub n: usize,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
}

impl SkewHamiltonian {
    /// The whole `2n x 2n` matrix, column-major (for tests).
    #[cfg(test)]
    pub fn dense(&self) -> Vec<f64> {
        let n = self.n;
        let m = 2 * n;
        let mut w = vec![0.0; m * m];
        for c in 0..n {
            for r in 0..n {
                w[r + c * m] = self.x[r + c * n];
                w[r + (c + n) * m] = self.y[r + c * n];
                w[r + n + c * m] = self.z[r + c * n];
                w[r + n + (c + n) * m] = self.x[c + r * n];
            }
        }
        w
    }

    /// The PVL reduction in place (module docs): afterwards `X` is upper Hessenberg and `Z`
    /// is zero. With `u` (the identity of order `2n`, column-major, on entry) the orthogonal
    /// symplectic `U` of `U^T W U` is accumulated into it.
    pub fn reduce_pvl(&mut self, mut u: Option<&mut [f64]>) {
        let n = self.n;
        if n < 2 {
            return;
        }
        let mut v = vec![0.0; n];
        let mut w = vec![0.0; n];
        for j in 0..n - 1 {
            let j1 = j + 1;
            let m = n - j1;
            // 1. diag(P, P) annihilating Z[j+2.., j].
            if m > 1 {
                let (beta, tau) = {
                    let col = &mut self.z[j * n + j1..j * n + n];
                    let (head, tail) = col.split_at_mut(1);
                    schur::reflector(head[0], tail)
                };
                if tau != 0.0 {
                    v[0] = 1.0;
                    v[1..m].copy_from_slice(&self.z[j * n + j1 + 1..j * n + n]);
                    self.z[j * n + j1] = beta;
                    self.z[j * n + j1 + 1..j * n + n].fill(0.0);
                    for r in j1 + 1..n {
                        self.z[j + r * n] = -self.z[r + j * n];
                    }
                    self.z[j + j1 * n] = -beta;
                    let v = &v[..m];
                    general_similarity(&mut self.x, n, j, j1, v, tau, &mut w);
                    skew_similarity(&mut self.y, n, 0, j1, v, tau, &mut w);
                    // Column and row j of Z are done; the rest of its support is j1...
                    skew_similarity(&mut self.z, n, j1, j1, v, tau, &mut w);
                    if let Some(u) = u.as_deref_mut() {
                        accumulate(u, n, j1, v, tau, &mut w);
                    }
                }
            }
            // 2. The symplectic rotation of coordinates j1 and n + j1 annihilating Z[j1, j].
            let (xv, zv) = (self.x[j1 + j * n], self.z[j1 + j * n]);
            if zv != 0.0 {
                let r = xv.hypot(zv);
                let (c, s) = (xv / r, -zv / r);
                self.rotate(j1, c, s);
                self.x[j1 + j * n] = r;
                self.z[j1 + j * n] = 0.0;
                self.z[j + j1 * n] = 0.0;
                if let Some(u) = u.as_deref_mut() {
                    // U <- U G: columns j1 and n + j1.
                    let mm = 2 * n;
                    for row in 0..mm {
                        let a = u[row + j1 * mm];
                        let b = u[row + (n + j1) * mm];
                        u[row + j1 * mm] = c * a - s * b;
                        u[row + (n + j1) * mm] = s * a + c * b;
                    }
                }
            }
            // 3. diag(P', P') annihilating X[j+2.., j].
            if m > 1 {
                let (beta, tau) = {
                    let col = &mut self.x[j * n + j1..j * n + n];
                    let (head, tail) = col.split_at_mut(1);
                    schur::reflector(head[0], tail)
                };
                if tau != 0.0 {
                    v[0] = 1.0;
                    v[1..m].copy_from_slice(&self.x[j * n + j1 + 1..j * n + n]);
                    self.x[j * n + j1] = beta;
                    self.x[j * n + j1 + 1..j * n + n].fill(0.0);
                    let v = &v[..m];
                    general_similarity(&mut self.x, n, j + 1, j1, v, tau, &mut w);
                    skew_similarity(&mut self.y, n, 0, j1, v, tau, &mut w);
                    skew_similarity(&mut self.z, n, j1, j1, v, tau, &mut w);
                    if let Some(u) = u.as_deref_mut() {
                        accumulate(u, n, j1, v, tau, &mut w);
                    }
                }
            }
        }
    }

    /// The similarity `G^T W G` by the symplectic rotation `G` of coordinates `i` and `n + i`
    /// (`G[i, i] = G[n+i, n+i] = c`, `G[i, n+i] = s = -G[n+i, i]`): rows and columns `i` and
    /// `n + i` of `W`, read from and written back to the blocks.
    fn rotate(&mut self, i: usize, c: f64, s: f64) {
        let n = self.n;
        let m = 2 * n;
        // Rows i and n + i of W: (X[i, :], Y[i, :]) and (Z[i, :], X[:, i]^T).
        let mut r1 = vec![0.0; m];
        let mut r2 = vec![0.0; m];
        for l in 0..n {
            r1[l] = self.x[i + l * n];
            r1[n + l] = self.y[i + l * n];
            r2[l] = self.z[i + l * n];
            r2[n + l] = self.x[l + i * n];
        }
        for l in 0..m {
            let (a, b) = (r1[l], r2[l]);
            r1[l] = c * a - s * b;
            r2[l] = s * a + c * b;
        }
        // Columns i and n + i after the rows: (X[:, i]; Z[:, i]) and (Y[:, i]; X[i, :]^T),
        // rows i and n + i from r1, r2.
        let mut c1 = vec![0.0; m];
        let mut c2 = vec![0.0; m];
        for l in 0..n {
            c1[l] = self.x[l + i * n];
            c1[n + l] = self.z[l + i * n];
            c2[l] = self.y[l + i * n];
            c2[n + l] = self.x[i + l * n];
        }
        c1[i] = r1[i];
        c1[n + i] = r2[i];
        c2[i] = r1[n + i];
        c2[n + i] = r2[n + i];
        for l in 0..m {
            let (a, b) = (c1[l], c2[l]);
            c1[l] = c * a - s * b;
            c2[l] = s * a + c * b;
        }
        // Write back: row i of X and Y and row i of Z from the rows (Y, Z kept skew), column
        // i of X from the column.
        for l in 0..n {
            if l != i {
                self.x[i + l * n] = r1[l];
                self.y[i + l * n] = r1[n + l];
                self.y[l + i * n] = -r1[n + l];
                self.z[i + l * n] = r2[l];
                self.z[l + i * n] = -r2[l];
                self.x[l + i * n] = c1[l];
            }
        }
        self.x[i + i * n] = c1[i];
        self.y[i + i * n] = 0.0;
        self.z[i + i * n] = 0.0;
    }
}

/// `X <- P X P` for `P = I - tau v v^T` acting on indices `first..first + v.len()`, where the
/// rows `first..` of the columns before `left_from` are already zero (left update skipped).
fn general_similarity(
    x: &mut [f64],
    n: usize,
    left_from: usize,
    first: usize,
    v: &[f64],
    tau: f64,
    w: &mut [f64],
) {
    let m = v.len();
    // Left: X[J, c] -= tau v (v . X[J, c]).
    for c in left_from..n {
        let col = &mut x[c * n + first..c * n + first + m];
        let s: f64 = col.iter().zip(v).map(|(a, b)| a * b).sum();
        let s = tau * s;
        for (a, b) in col.iter_mut().zip(v) {
            *a -= s * b;
        }
    }
    // Right: X[:, J] -= tau (X[:, J] v) v^T.
    let w = &mut w[..n];
    w.fill(0.0);
    for (jj, &vj) in v.iter().enumerate() {
        let col = &x[(first + jj) * n..(first + jj) * n + n];
        for (a, b) in w.iter_mut().zip(col) {
            *a += vj * b;
        }
    }
    for (jj, &vj) in v.iter().enumerate() {
        let s = tau * vj;
        let col = &mut x[(first + jj) * n..(first + jj) * n + n];
        for (a, b) in col.iter_mut().zip(w.iter()) {
            *a -= s * b;
        }
    }
}

/// `Y <- P Y P` for skew-symmetric `Y` supported on indices `from..n`, `P = I - tau v v^T`
/// on `first..first + v.len()`: `P Y P = Y + tau (v w^T - w v^T)`, `w = Y v` (`v^T Y v = 0`),
/// computed so that the result stays exactly skew-symmetric.
fn skew_similarity(
    y: &mut [f64],
    n: usize,
    from: usize,
    first: usize,
    v: &[f64],
    tau: f64,
    w: &mut [f64],
) {
    let m = v.len();
    let w = &mut w[..n];
    w.fill(0.0);
    for (jj, &vj) in v.iter().enumerate() {
        let col = &y[(first + jj) * n + from..(first + jj) * n + n];
        for (a, b) in w[from..].iter_mut().zip(col) {
            *a += vj * b;
        }
    }
    for x in w[from..].iter_mut() {
        *x *= tau;
    }
    // Columns J: Y[r, c] += v_r w_c - w_r v_c (tau folded into w), all rows of the support.
    for (jj, &vc) in v.iter().enumerate() {
        let c = first + jj;
        let wc = w[c];
        let col = &mut y[c * n..c * n + n];
        for r in from..first {
            col[r] -= w[r] * vc;
        }
        for (ii, &vr) in v.iter().enumerate() {
            let r = first + ii;
            col[r] += vr * wc - w[r] * vc;
        }
    }
    // Columns outside J (from..first): rows J get v_r w_c.
    for c in from..first {
        let wc = w[c];
        let col = &mut y[c * n + first..c * n + first + m];
        for (a, &vr) in col.iter_mut().zip(v) {
            *a += vr * wc;
        }
    }
}

/// `U <- U diag(P, P)` for `U` of order `2n`, `P` acting on `first..first + v.len()`.
fn accumulate(u: &mut [f64], n: usize, first: usize, v: &[f64], tau: f64, w: &mut [f64]) {
    let mm = 2 * n;
    let mut ww = vec![0.0; mm];
    let _ = w;
    for half in [0, n] {
        ww.fill(0.0);
        for (jj, &vj) in v.iter().enumerate() {
            let col = &u[(half + first + jj) * mm..(half + first + jj) * mm + mm];
            for (a, b) in ww.iter_mut().zip(col) {
                *a += vj * b;
            }
        }
        for (jj, &vj) in v.iter().enumerate() {
            let s = tau * vj;
            let col = &mut u[(half + first + jj) * mm..(half + first + jj) * mm + mm];
            for (a, b) in col.iter_mut().zip(ww.iter()) {
                *a -= s * b;
            }
        }
    }
}

/// The Hamiltonian matrix `J H(k)` of linkfish's canonical form ([`crate::krein::KreinPencil`],
/// coordinates `(Pi, P_y, p_theta, theta)`: `q = (Pi, theta)`, `p = (P_y, p_theta)`) at
/// uniform stiffness `k`.
pub(crate) fn of_krein(form: &crate::krein::KreinPencil, k: f64) -> Hamiltonian {
    let h = form.hessian_uniform(k);
    let dim = h.nrows();
    let joints = dim / 2 - 1;
    let qi: Vec<usize> = std::iter::once(0).chain(2 + joints..dim).collect();
    let pi: Vec<usize> = std::iter::once(1).chain(2..2 + joints).collect();
    Hamiltonian::from_hessian(h.as_slice(), dim, &qi, &pi)
}

/// The reciprocal condition numbers `s_i = |y_i^H x_i| / (|x_i| |y_i|)` of the eigenvalues of
/// the real Schur form `T` (column-major, order `n`, `2 x 2` blocks in standard form; `re`,
/// `im` its eigenvalues in the order of its diagonal), as LAPACK's `dtrsna` defines them:
/// `x_i`, `y_i` the right and left eigenvectors, by back- and forward substitution in complex
/// arithmetic (`O(n^2)` each). A perturbation `E` moves a simple eigenvalue by at most
/// `|E|_2 / s_i` to first order. A zero (an exactly repeated eigenvalue, a singular
/// substitution) is returned as 0.
fn eigenvalue_conditions(t: &[f64], n: usize, re: &[f64], im: &[f64]) -> Vec<f64> {
    use nalgebra::Complex;
    type C = Complex<f64>;
    let at = |r: usize, c: usize| t[r + c * n];
    // Blocks: start and order.
    let mut start = vec![0usize; n];
    let mut order = vec![1usize; n];
    let mut i = 0;
    while i < n {
        if i + 1 < n && im[i] != 0.0 {
            start[i] = i;
            start[i + 1] = i;
            order[i] = 2;
            order[i + 1] = 2;
            i += 2;
        } else {
            start[i] = i;
            i += 1;
        }
    }
    // Solves the 1 x 1 or 2 x 2 system (B - mu I) z = r for the block at `p` of `T` (or of
    // `T^T` when `transpose`); None when singular.
    let solve = |p: usize, ord: usize, mu: C, r: [C; 2], transpose: bool| -> Option<[C; 2]> {
        if ord == 1 {
            let d = C::new(at(p, p), 0.0) - mu;
            if d.norm() == 0.0 {
                return None;
            }
            return Some([r[0] / d, C::new(0.0, 0.0)]);
        }
        let (b, c) = if transpose {
            (at(p + 1, p), at(p, p + 1))
        } else {
            (at(p, p + 1), at(p + 1, p))
        };
        let m00 = C::new(at(p, p), 0.0) - mu;
        let m11 = C::new(at(p + 1, p + 1), 0.0) - mu;
        let det = m00 * m11 - C::new(b * c, 0.0);
        if det.norm() == 0.0 {
            return None;
        }
        Some([(r[0] * m11 - r[1] * b) / det, (m00 * r[1] - r[0] * c) / det])
    };
    let mut out = vec![0.0; n];
    let mut x = vec![C::new(0.0, 0.0); n];
    let mut y = vec![C::new(0.0, 0.0); n];
    let mut i = 0;
    while i < n {
        let p = start[i];
        let ord = order[i];
        let mu = C::new(re[p], im[p].abs());
        x.fill(C::new(0.0, 0.0));
        y.fill(C::new(0.0, 0.0));
        if ord == 1 {
            x[p] = C::new(1.0, 0.0);
            y[p] = C::new(1.0, 0.0);
        } else {
            // [[a, b], [c, a]] - mu I with mu = a + i beta: x = (b, i beta); for T^T
            // ([[a, c], [b, a]]): y~ = (c, i beta), y = conj(y~) for y^H T = mu y^H.
            let beta = im[p].abs();
            x[p] = C::new(at(p, p + 1), 0.0);
            x[p + 1] = C::new(0.0, beta);
            y[p] = C::new(at(p + 1, p), 0.0);
            y[p + 1] = C::new(0.0, beta);
        }
        // Right: blocks above p, bottom-up: (T_qq - mu) x_q = -sum_{r > q} T_qr x_r, the
        // sums kept in `x` itself (column by column, contiguous) as the blocks are solved.
        let mut ok = true;
        for col in p..p + ord {
            let xc = x[col];
            for (xr, &t) in x[..p].iter_mut().zip(&t[col * n..col * n + p]) {
                *xr -= xc * t;
            }
        }
        let mut q_end = p;
        while q_end > 0 && ok {
            let q = start[q_end - 1];
            let oq = order[q_end - 1];
            let r = [x[q], if oq == 2 { x[q + 1] } else { C::new(0.0, 0.0) }];
            match solve(q, oq, mu, r, false) {
                Some(z) => {
                    x[q] = z[0];
                    if oq == 2 {
                        x[q + 1] = z[1];
                    }
                    for (e, &ze) in z.iter().enumerate().take(oq) {
                        let col = q + e;
                        for (xr, &t) in x[..q].iter_mut().zip(&t[col * n..col * n + q]) {
                            *xr -= ze * t;
                        }
                    }
                }
                None => ok = false,
            }
            q_end = q;
        }
        // Left (eigenvector of T^T for mu, conjugated at the end): blocks below, top-down:
        // (T_qq^T - mu) y_q = -sum_{r < q} T_rq y_r over r >= p.
        let mut q = p + ord;
        while q < n && ok {
            let oq = order[q];
            let mut r = [C::new(0.0, 0.0); 2];
            for (e, rr) in r.iter_mut().enumerate().take(oq) {
                let col = q + e;
                let mut acc = C::new(0.0, 0.0);
                for (row, yr) in y.iter().enumerate().take(q).skip(p) {
                    acc += *yr * at(row, col);
                }
                *rr = -acc;
            }
            match solve(q, oq, mu, r, true) {
                Some(z) => {
                    y[q] = z[0];
                    if oq == 2 {
                        y[q + 1] = z[1];
                    }
                }
                None => ok = false,
            }
            q += oq;
        }
        let value = if ok {
            // y~ solves T^T y~ = mu y~, i.e. y~^T T = mu y~^T: the left eigenvector y = conj(y~),
            // y^H x = y~^T x.
            let dot: C = x.iter().zip(&y).map(|(a, b)| a * b).sum();
            let nx = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            let ny = y.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            let v = dot.norm() / (nx * ny);
            if v.is_finite() { v } else { 0.0 }
        } else {
            0.0
        };
        for o in out.iter_mut().skip(p).take(ord) {
            *o = value;
        }
        i = p + ord;
    }
    out
}

/// The first-order error bound of an eigenvalue `mu_i` of the half-size solve is
/// `ERROR_FACTOR * n * eps * |W|_F^2 / s_i` (`s_i` its reciprocal condition number in `T`): the
/// PVL reduction and the QR iteration are orthogonal similarities of the computed `W^2`
/// (backward error `~ n eps |W^2|_F`), and forming `W^2` itself errs by `~ n eps |W|_F^2`.
pub const ERROR_FACTOR: f64 = 10.0;

/// Every decision of [`judge`] must hold with `DECISION_MARGIN` times the error bounds
/// ([`ERROR_FACTOR`]) of the eigenvalues it involves: `|mu_i|` (the sign of `mu`, on the axis
/// or real), the distance of `mu_i` to every other `mu_j` (a pair of real `mu` cannot be a
/// complex pair split by rounding, a complex pair cannot be two real ones joined), `|Im mu|`.
pub const DECISION_MARGIN: f64 = 10.0;

/// An unstable eigenvalue found by the half-size solve stands for the dense test's verdict
/// only with a growth rate above `GROWTH_MARGIN * sqrt(QUADRATIC_TOLERANCE_FACTOR * 2N * eps)
/// * s` (`s` the balanced norm of `A'`): four times the largest `sqrt(d^2)` the dense test
/// could call zero ([`stability::QUADRATIC_TOLERANCE_FACTOR`], the cap of its pair tolerance).
pub const GROWTH_MARGIN: f64 = 4.0;

/// Whether the dense test ([`stability`]) takes the unstable eigenvalue `l` (`Im l >= 0`) for
/// a real one (a divergence) or a complex one (flutter), `None` when that is not clear: it
/// groups `l` with its conjugate when they are within its cluster radius
/// ([`stability::CLUSTER_RADIUS`]` * s`) and then calls the pair real (their centre is), so a
/// quartet whose imaginary part is below half the radius is a divergence to it. Clear when
/// `2 Im l` is below half the radius or above twice it.
pub(crate) fn dense_kind_is_real(l: nalgebra::Complex<f64>, scale: f64) -> Option<bool> {
    let radius = stability::CLUSTER_RADIUS * scale;
    let gap = 2.0 * l.im.abs();
    if gap <= 0.5 * radius {
        Some(true)
    } else if gap >= 2.0 * radius {
        Some(false)
    } else {
        None
    }
}

/// The verdict of the half-size solve where it is clear by its own error bounds.
#[derive(Debug, Clone)]
pub(crate) struct HalfJudgement {
    /// The verdict from the unrefined eigenvalues.
    pub verdict: stability::Verdict,
    /// The `2N` eigenvalues `+-sqrt(mu)`: exactly on the imaginary axis for a negative real
    /// `mu`, exactly real for a positive one, a quartet for a complex pair.
    pub eigenvalues: Vec<nalgebra::Complex<f64>>,
    /// The unstable eigenvalues (`Re > 0`, `Im >= 0`, one per quartet or real pair), as
    /// indices into `eigenvalues`, whose growth rate may be the largest within their error
    /// `~ n eps |W|^2 / |lambda|`: those to refine.
    pub candidates: Vec<usize>,
    /// The rest of the unstable eigenvalues (`Re > 0`, `Im >= 0`).
    pub others: Vec<usize>,
    /// The first-order error bound of each eigenvalue ([`ERROR_FACTOR`]; that of its `mu`
    /// over `2 |lambda|`).
    pub errors: Vec<f64>,
}

/// The verdict of `J H(k)` by the square-reduced method where its own error bounds make it
/// clear (module docs), `None` otherwise (the caller then solves `A'` densely): every
/// decision about the `mu` holds by [`DECISION_MARGIN`] times their error bounds
/// ([`ERROR_FACTOR`]), the parity of the real pairs equals the certified sign of `det A'`
/// (`determinant_sign`, [`stability::StaticStiffness`]; `None` is unclear), and every unstable
/// eigenvalue grows faster than [`GROWTH_MARGIN`] allows and is not in a group of three or
/// more eigenvalues within the dense test's cluster radius (`scale` is the dense test's
/// balanced norm `s` of `A'`).
pub(crate) fn judge(
    form: &crate::krein::KreinPencil,
    k: f64,
    determinant_sign: Option<f64>,
    scale: f64,
) -> Option<HalfJudgement> {
    use nalgebra::Complex;
    if k == 0.0 {
        return None;
    }
    let sign = determinant_sign?;
    let w = of_krein(form, k);
    let n = w.n;
    let sq = w.squared_eigenvalues(stability::EIGEN_ITERATIONS_PER_ROW * n)?;
    let eps = f64::EPSILON;
    let unit = ERROR_FACTOR * n as f64 * eps * sq.norm * sq.norm;
    // Error bounds of the mu; an infinite one (a zero condition) is never clear.
    let err: Vec<f64> = sq
        .conditions
        .iter()
        .map(|&c| if c > 0.0 { unit / c } else { f64::INFINITY })
        .collect();
    if err.iter().any(|e| !e.is_finite()) {
        return None;
    }
    // The diagonal blocks of T: (first index, order).
    let mut blocks: Vec<(usize, usize)> = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && sq.im[i] != 0.0 {
            blocks.push((i, 2));
            i += 2;
        } else {
            blocks.push((i, 1));
            i += 1;
        }
    }
    let mu = |i: usize| Complex::new(sq.re[i], sq.im[i].abs());
    // At most one real mu may lie within its error bound of 0 (a divergence pair being born
    // or dying: a simple mu through 0), provided it is resolved from every other: it is then
    // certainly real, and its sign is the one the certified sign of det A' leaves it.
    let mut near_zero: Option<usize> = None;
    for (bi, &(i, order)) in blocks.iter().enumerate() {
        let z = mu(i);
        let m = DECISION_MARGIN * err[i];
        if z.norm() <= m {
            if order == 2 || near_zero.is_some() {
                return None;
            }
            near_zero = Some(i);
        }
        if order == 2 && z.im <= m {
            return None;
        }
        for &(j, _) in &blocks[bi + 1..] {
            let zj = mu(j);
            let mm = DECISION_MARGIN * (err[i] + err[j]);
            if (z - zj).norm() <= mm || (z - zj.conj()).norm() <= mm {
                return None;
            }
        }
    }
    // det A' = prod(-mu): negative exactly when the real pairs are odd in number.
    let odd = sign < 0.0;
    let real_elsewhere = blocks
        .iter()
        .filter(|&&(i, order)| order == 1 && Some(i) != near_zero && sq.re[i] > 0.0)
        .count();
    let zero_is_real = odd != (real_elsewhere % 2 == 1);
    if near_zero.is_none() && zero_is_real {
        return None;
    }
    // lambda = +-sqrt(mu).
    let mut eigenvalues = Vec::with_capacity(2 * n);
    let mut undetermined = None;
    for &(i, order) in &blocks {
        let z = mu(i);
        if order == 2 {
            let l = z.sqrt();
            let l = Complex::new(l.re.abs(), l.im.abs());
            eigenvalues.extend([l, l.conj(), -l, -l.conj()]);
        } else if Some(i) == near_zero {
            let r = z.re.abs().sqrt();
            if zero_is_real {
                undetermined = Some(eigenvalues.len());
                eigenvalues.extend([Complex::new(r, 0.0), Complex::new(-r, 0.0)]);
            } else {
                eigenvalues.extend([Complex::new(0.0, r), Complex::new(0.0, -r)]);
            }
        } else if z.re < 0.0 {
            let w = (-z.re).sqrt();
            eigenvalues.extend([Complex::new(0.0, w), Complex::new(0.0, -w)]);
        } else {
            let g = z.re.sqrt();
            eigenvalues.extend([Complex::new(g, 0.0), Complex::new(-g, 0.0)]);
        }
    }
    // The error bound of an unrefined lambda: that of its mu over 2 |lambda|.
    let lambda_err: Vec<f64> = blocks
        .iter()
        .flat_map(|&(i, order)| {
            std::iter::repeat_n(err[i] / (2.0 * mu(i).norm().sqrt()), 2 * order)
        })
        .collect();
    let unstable: Vec<usize> = (0..eigenvalues.len())
        .filter(|&i| eigenvalues[i].re > 0.0 && eigenvalues[i].im >= 0.0)
        .filter(|&i| Some(i) != undetermined)
        .collect();
    // A real pair at the origin within rounding: its growth is the dense test's rounding, so
    // it must be left to the dense test unless a clear instability outgrows it.
    if undetermined.is_some() && unstable.is_empty() {
        return None;
    }
    if unstable.is_empty() {
        return Some(HalfJudgement {
            verdict: stability::Verdict::Stable,
            eigenvalues,
            candidates: Vec::new(),
            others: Vec::new(),
            errors: lambda_err,
        });
    }
    let clear = GROWTH_MARGIN
        * (stability::QUADRATIC_TOLERANCE_FACTOR * (2 * n) as f64 * eps).sqrt()
        * scale;
    let cluster = stability::CLUSTER_RADIUS * scale;
    let error = |i: usize| DECISION_MARGIN * lambda_err[i];
    for &i in &unstable {
        let l = eigenvalues[i];
        // Either beyond the cap of the dense test's pair tolerance, or alone (its mirror image
        // -conj(lambda) and every other eigenvalue farther than twice the dense cluster
        // radius), so that the dense test judges it as a simple eigenvalue, unstable beyond
        // its linear tolerance.
        let g = l.re - error(i);
        let alone = 2.0 * g > 2.0 * cluster
            && eigenvalues
                .iter()
                .filter(|z| (*z - l).norm() <= 2.0 * cluster + error(i))
                .count()
                == 1;
        if g <= clear && !alone {
            return None;
        }
        let near = eigenvalues
            .iter()
            .filter(|z| (*z - l).norm() <= 2.0 * cluster)
            .count();
        if near > 2 {
            return None;
        }
    }
    let (top, kind) = unstable
        .iter()
        .map(|&i| (eigenvalues[i].re - error(i), i))
        .fold((f64::NEG_INFINITY, 0), |a, b| if b.0 > a.0 { b } else { a });
    let _ = kind;
    let (candidates, mut others): (Vec<usize>, Vec<usize>) = unstable
        .iter()
        .partition(|&&i| eigenvalues[i].re + error(i) >= top);
    if let Some(u) = undetermined {
        // Its growth is at most sqrt(DECISION_MARGIN * err) (|mu| within that of 0).
        let bound = near_zero.map_or(0.0, |i| (DECISION_MARGIN * err[i]).sqrt());
        if top <= 2.0 * bound {
            return None;
        }
        others.push(u);
    }
    let best = candidates
        .iter()
        .copied()
        .max_by(|&x, &y| eigenvalues[x].re.total_cmp(&eigenvalues[y].re))?;
    let verdict = if dense_kind_is_real(eigenvalues[best], scale)? {
        stability::Verdict::Divergence
    } else {
        stability::Verdict::Flutter
    };
    Some(HalfJudgement {
        verdict,
        eigenvalues,
        candidates,
        others,
        errors: lambda_err,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::KLine;

    fn random_hamiltonian(n: usize, seed: u64) -> Hamiltonian {
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
        let mut g = vec![0.0; n * n];
        let mut q = vec![0.0; n * n];
        for c in 0..n {
            for r in 0..=c {
                let (x, y) = (next(), next());
                g[r + c * n] = x;
                g[c + r * n] = x;
                q[r + c * n] = y;
                q[c + r * n] = y;
            }
        }
        Hamiltonian { n, a, g, q }
    }

    fn matmul(a: &[f64], b: &[f64], m: usize) -> Vec<f64> {
        let mut c = vec![0.0; m * m];
        for j in 0..m {
            for l in 0..m {
                let blj = b[l + j * m];
                for i in 0..m {
                    c[i + j * m] += a[i + l * m] * blj;
                }
            }
        }
        c
    }

    fn transpose(a: &[f64], m: usize) -> Vec<f64> {
        let mut t = vec![0.0; m * m];
        for j in 0..m {
            for i in 0..m {
                t[j + i * m] = a[i + j * m];
            }
        }
        t
    }

    fn fro(a: &[f64]) -> f64 {
        a.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    #[test]
    fn conditions_are_those_of_the_eigenvectors() {
        // Against left and right eigenvectors found by inverse iteration with a complex LU of
        // T - mu I (shifted by a relative 1e-10), on the Schur forms of random matrices with
        // real and complex eigenvalues.
        use nalgebra::{Complex, DMatrix, DVector};
        for (n, seed) in [(5usize, 11u64), (12, 12), (30, 13)] {
            let w = random_hamiltonian(n, seed);
            let dense = w.dense();
            let m = 2 * n;
            let r = schur::real_schur(dense, m, 200 * m, true, false).unwrap();
            let conds = eigenvalue_conditions(&r.t, m, &r.wr, &r.wi);
            let t = DMatrix::from_column_slice(m, m, &r.t).map(|v| Complex::new(v, 0.0));
            for (i, &cond) in conds.iter().enumerate() {
                let mu = Complex::new(r.wr[i], r.wi[i].abs());
                let shift = mu * (1.0 + 1e-10);
                let vector = |mat: &DMatrix<Complex<f64>>| {
                    let lu = (mat - DMatrix::identity(m, m) * shift).lu();
                    let mut x =
                        DVector::from_fn(m, |r, _| Complex::new(1.0 + r as f64 * 0.37, 0.1));
                    for _ in 0..3 {
                        x = lu.solve(&x).unwrap();
                        let norm = x.norm();
                        x /= Complex::new(norm, 0.0);
                    }
                    x
                };
                let x = vector(&t);
                let y = vector(&t.transpose());
                let s = (y.transpose() * &x)[(0, 0)].norm();
                assert!((s - cond).abs() <= 1e-6 * s, "n={n} i={i}: {s} vs {cond}");
            }
        }
    }

    #[test]
    fn judgements_equal_the_dense_verdict() {
        // Cells of linkfish's chains across the stable window, its flutter and divergence
        // sides, b near 1, and close to every end of the stable intervals (Krein collisions
        // and divergence onsets, where mu passes 0) and every zero of det A': wherever the
        // half-size solve gives a verdict, it is the dense test's.
        let (mut judged, mut total) = (0, 0);
        for (links, k_max) in [
            (4usize, 6.0),
            (8, 10.0),
            (16, 40.0),
            (32, 140.0),
            (64, 480.0),
        ] {
            for b in [0.2, 0.6, 0.99, 1.01] {
                let line = KLine::new(links, b).unwrap();
                let mut ks: Vec<f64> = (1..=12).map(|i| k_max * i as f64 / 12.0).collect();
                let mut ends: Vec<f64> = line.divergence_stiffnesses().to_vec();
                if links <= 16 {
                    for iv in crate::boundary::stable_intervals(links, b, k_max).unwrap() {
                        ends.extend(iv);
                    }
                }
                for e in ends.into_iter().filter(|e| *e > 0.0 && *e < k_max) {
                    for d in [1e-9, 1e-6, 1e-3] {
                        ks.push(e * (1.0 - d));
                        ks.push(e * (1.0 + d));
                    }
                }
                for k in ks {
                    total += 1;
                    let scale = stability::eigenvalues_and_scale(&line.reduced_jacobian(k))
                        .unwrap()
                        .1;
                    let Some(h) = judge(line.pencil(), k, line.determinant_sign(k), scale) else {
                        continue;
                    };
                    judged += 1;
                    let dense = line.spectrum(k).unwrap();
                    let at = format!("N={links} b={b} k={k}");
                    assert_eq!(h.verdict, dense.verdict, "{at}");
                    // The same spectrum: 2N eigenvalues, as many unstable ones (one per quartet
                    // or real pair), the fastest growth before refinement within its error
                    // bound plus the dense test's linear tolerance (1e-9 of its balanced norm).
                    assert_eq!(h.eigenvalues.len(), 2 * links, "{at}");
                    let unstable = dense
                        .eigenvalues
                        .iter()
                        .filter(|z| z.re > 0.0 && z.im >= 0.0)
                        .count();
                    assert_eq!(h.candidates.len() + h.others.len(), unstable, "{at}");
                    let (growth, bound) = h
                        .candidates
                        .iter()
                        .map(|&i| (h.eigenvalues[i].re, h.errors[i]))
                        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
                    assert!(
                        (growth - dense.growth_rate).abs()
                            <= bound + stability::LINEAR_TOLERANCE * dense.scale,
                        "{at}: {growth} vs {}",
                        dense.growth_rate
                    );
                }
            }
        }
        println!("judged {judged} of {total}");
        assert!(judged * 2 > total, "judged {judged} of {total}");
    }

    #[test]
    fn pvl_is_an_orthogonal_symplectic_reduction() {
        for (n, seed) in [(1, 1), (2, 2), (3, 3), (5, 4), (8, 5), (17, 6), (32, 7)] {
            let w = random_hamiltonian(n, seed);
            let s = w.square();
            let m = 2 * n;
            let before = s.dense();
            let mut red = s.clone();
            let mut u = vec![0.0; m * m];
            for i in 0..m {
                u[i + i * m] = 1.0;
            }
            red.reduce_pvl(Some(&mut u));
            let after = red.dense();
            let scale = fro(&before);
            // U^T U = I.
            let mut utu = matmul(&transpose(&u, m), &u, m);
            for i in 0..m {
                utu[i + i * m] -= 1.0;
            }
            assert!(
                fro(&utu) <= 1e-14 * m as f64,
                "n={n}: orthogonality {}",
                fro(&utu)
            );
            // U^T J U = J.
            let mut j = vec![0.0; m * m];
            for i in 0..n {
                j[i + (n + i) * m] = 1.0;
                j[n + i + i * m] = -1.0;
            }
            let mut ujt = matmul(&transpose(&u, m), &matmul(&j, &u, m), m);
            for (x, y) in ujt.iter_mut().zip(&j) {
                *x -= y;
            }
            assert!(
                fro(&ujt) <= 1e-14 * m as f64,
                "n={n}: symplecticity {}",
                fro(&ujt)
            );
            // U (U^T W^2 U) U^T = W^2.
            let mut back = matmul(&u, &matmul(&after, &transpose(&u, m), m), m);
            for (x, y) in back.iter_mut().zip(&before) {
                *x -= y;
            }
            assert!(
                fro(&back) <= 1e-14 * m as f64 * scale,
                "n={n}: similarity {}",
                fro(&back)
            );
            // Z = 0 exactly, X upper Hessenberg exactly.
            assert!(red.z.iter().all(|&v| v == 0.0), "n={n}: Z {:?}", red.z);
            for c in 0..n {
                for r in c + 2..n {
                    assert_eq!(red.x[r + c * n], 0.0, "n={n}: X[{r}, {c}]");
                }
                for r in 0..n {
                    assert_eq!(red.y[r + c * n], -red.y[c + r * n], "n={n}: Y skew");
                }
            }
        }
    }

    #[test]
    fn squared_eigenvalues_match_the_general_schur() {
        let mut cases: Vec<(String, Hamiltonian)> = (0..6)
            .map(|s| {
                (
                    format!("random {s}"),
                    random_hamiltonian(3 + 5 * s, 100 + s as u64),
                )
            })
            .collect();
        for links in [4usize, 8, 16, 32, 64] {
            let line = KLine::new(links, 0.3).unwrap();
            for k in [5.0, 50.0, 400.0] {
                cases.push((format!("N={links} k={k}"), of_krein(line.pencil(), k)));
            }
        }
        for (name, w) in cases {
            let n = w.n;
            let dense = w.dense();
            let general = schur::real_schur(dense, 2 * n, 200 * n, false, false).unwrap();
            let sq = w.clone().squared_eigenvalues(100 * n).unwrap();
            // Each mu of the half-size solve against the nearest lambda^2 of the general one.
            let squares: Vec<nalgebra::Complex<f64>> = general
                .wr
                .iter()
                .zip(&general.wi)
                .map(|(&r, &i)| nalgebra::Complex::new(r, i).powi(2))
                .collect();
            // Within the error bound of each mu (module docs, `ERROR_FACTOR`) plus that of the
            // general solve's lambda squared (2 |lambda| times its backward error, 1e-12 |W|).
            let unit = ERROR_FACTOR * n as f64 * f64::EPSILON * sq.norm * sq.norm;
            let mut worst = 0.0_f64;
            for i in 0..n {
                let mu = nalgebra::Complex::new(sq.re[i], sq.im[i]);
                let d = squares
                    .iter()
                    .map(|s| (s - mu).norm())
                    .fold(f64::INFINITY, f64::min);
                let bound = unit / sq.conditions[i] + 2.0 * mu.norm().sqrt() * 1e-12 * sq.norm;
                worst = worst.max(d / bound);
            }
            println!("{name}: worst error / bound {worst:.2e}");
            assert!(worst <= 1.0, "{name}: {worst}");
        }
    }
}
