//! The real Schur form of a dense matrix: Householder reduction to Hessenberg form, then the
//! implicit double-shift (Francis) QR iteration of LAPACK's `dlahqr`, on one contiguous
//! column-major buffer (no allocation per step; plain slice loops; an odd leading dimension,
//! so that the rows a sweep walks along do not share a few cache sets).
//!
//! # Algorithm
//! * Hessenberg reduction by Householder reflectors `P_i = I - tau v v^T` annihilating column
//!   `i` below its subdiagonal, `H <- P_i H P_i`: faer's (`faer::linalg::evd::hessenberg`,
//!   fused, vectorised updates; blocked, its panels applied as matrix products, from order
//!   `FAER_BLOCKED_MIN` on) from order `FAER_HESSENBERG_MIN` on, LAPACK's plain `dgehd2`
//!   below it.
//! * Double-shift QR sweeps (`dlahqr`): the shifts are the eigenvalues of the trailing `2 x 2`
//!   block of the active window, with LAPACK's exceptional shifts after every 10 sweeps without
//!   a deflation (alternately from the bottom and the top of the window). A sweep starts where
//!   two consecutive subdiagonal entries are small enough, and chases a `3 x 3` bulge down by
//!   reflectors (applied in blocks of `SWEEP_BLOCK` to the columns beyond the bulge, one
//!   contiguous piece of each column at a time). A subdiagonal entry `h(k, k-1)` is set to zero when
//!   `|h(k, k-1)| <= eps (|h(k-1, k-1)| + |h(k, k)|)` and Ahues and Kressner's conservative
//!   test also holds (`min(|h(k,k-1)|, |h(k-1,k)|) * max(..)/s <= eps min(|h(k,k)|,
//!   |h(k-1,k-1) - h(k,k)|) * max(..)/s`, LAPACK 3.1 onwards), which keeps the relative
//!   accuracy of small eigenvalues next to large ones.
//! * Every `2 x 2` block that splits off is put in standard form (`dlanv2`): real eigenvalues
//!   make it upper triangular (its subdiagonal exactly 0); a complex pair gives
//!   `[[a, b], [c, a]]` with `b c < 0` and eigenvalues `a +- i sqrt(|b| |c|)`.
//!
//! Every transformation is an orthogonal similarity, and every entry set to zero is below
//! `eps` times its neighbours on the diagonal, so the computed `T` is the exact Schur form of
//! `A + E` with `|E|_F <= p(n) eps |A|_F` for a modest polynomial `p` (backward stability, as
//! for LAPACK's `dhseqr`): the eigenvalues are those of a matrix within `~ n eps |A|_F` of
//! `A`. `tests` check that backward error on random and linkfish matrices, `Q T Q^T = A` to
//! that accuracy, and the eigenvalues against nalgebra's.
//!
//! # Eigenvalues only
//! Without `want_t` (LAPACK's `WANTT = false`) each sweep transforms the active window only:
//! the window never reads the rows above it or the columns to its right, so the iterations,
//! the diagonal blocks of `T` and the eigenvalues are the same bit for bit as with `want_t`,
//! while the entries of `T` outside the diagonal blocks are left incomplete.

/// From this order on the Hessenberg reduction is faer's (blocked, vectorised); below it the
/// plain one (`dgehd2`), whose lower set-up cost wins there (measured on the maps: N = 16,
/// n = 32: the plain one 20 % less CPU time; N = 32, n = 64: faer's 40 % less time; N = 64,
/// n = 128: faer's 25 % less CPU time).
const FAER_HESSENBERG_MIN: usize = 48;
/// From this order on faer's Hessenberg reduction takes its blocked path (panels of
/// reflectors applied to the rest of the matrix as matrix products), which faer's defaults
/// keep for orders of 256 and more. Instructions per dense solve of a map's anchor (the
/// balanced reduced Jacobian, counted by callgrind), blocked against unblocked: order 48
/// (N = 24) +0.2 %, 64 (N = 32) -7 %, 96 (N = 48) -15 %, 128 (N = 64) -19 %, the reduction
/// itself 1 %, 19 %, 41 % and 50 % cheaper. Natively only: in WebAssembly the blocked path
/// made the N = 64 map 1.2 times slower (two packages called alternately in one Node
/// process), so there it stays at faer's default (order 256).
#[cfg(not(target_arch = "wasm32"))]
const FAER_BLOCKED_MIN: usize = 64;
/// See the native [`FAER_BLOCKED_MIN`]: faer's default in WebAssembly.
#[cfg(target_arch = "wasm32")]
const FAER_BLOCKED_MIN: usize = 256;
/// Reflectors of a QR sweep applied together to the columns beyond the bulge.
const SWEEP_BLOCK: usize = 16;
/// LAPACK's `dlahqr`: sweeps without a deflation before an exceptional shift.
const EXCEPTIONAL_SHIFT_PERIOD: usize = 10;
/// LAPACK's `dlahqr`: the exceptional shift `h(i, i) + 0.75 s` ...
const EXCEPTIONAL_DIAGONAL: f64 = 0.75;
/// ... with off-diagonal `-0.4375 s` (and `s` below).
const EXCEPTIONAL_OFF_DIAGONAL: f64 = -0.4375;

/// The real Schur form of an `n x n` matrix.
#[derive(Debug, Clone)]
pub(crate) struct RealSchur {
    /// `T`, column-major (`t[i + j n]`): upper quasi-triangular, its `2 x 2` blocks in standard
    /// form. With `want_t = false` only its diagonal blocks are complete.
    pub t: Vec<f64>,
    /// Real parts of the eigenvalues, in the order of the diagonal of `T` (a complex pair takes
    /// two consecutive places, positive imaginary part first).
    pub wr: Vec<f64>,
    /// Imaginary parts of the eigenvalues.
    pub wi: Vec<f64>,
    /// The orthogonal `Q` (column-major) with `A = Q T Q^T`, when requested (the tests check
    /// the decomposition with it; the verdict never needs it).
    #[cfg_attr(not(test), allow(dead_code))]
    pub q: Option<Vec<f64>>,
}

/// The real Schur form of the column-major `n x n` matrix `a` (consumed as the workspace),
/// with at most `max_sweeps` QR sweeps in all; `None` when the cap is reached or a value is
/// not finite. `want_t` completes all of `T` (else its diagonal blocks only); `want_q` also
/// accumulates `Q` (implies `want_t`).
pub(crate) fn real_schur(
    mut a: Vec<f64>,
    n: usize,
    max_sweeps: usize,
    want_t: bool,
    want_q: bool,
) -> Option<RealSchur> {
    assert_eq!(a.len(), n * n, "real_schur: buffer of the wrong size");
    let want_t = want_t || want_q;
    let mut q = want_q.then(|| {
        let mut q = vec![0.0; n * n];
        for i in 0..n {
            q[i + i * n] = 1.0;
        }
        q
    });
    // The leading dimension is odd: with an even one (a power of two, say) the rows of the
    // sweeps, `ld` doubles apart, fall into a few cache sets and evict each other.
    let ld = n | 1;
    let mut h = vec![0.0; ld * n];
    for j in 0..n {
        h[j * ld..j * ld + n].copy_from_slice(&a[j * n..j * n + n]);
    }
    if n >= FAER_HESSENBERG_MIN {
        hessenberg(&mut h, n, ld, q.as_deref_mut());
    } else {
        hessenberg_householder(&mut h, n, ld, q.as_deref_mut());
    }
    let mut wr = vec![0.0; n];
    let mut wi = vec![0.0; n];
    if !hqr(
        &mut h,
        n,
        ld,
        want_t,
        max_sweeps,
        &mut wr,
        &mut wi,
        q.as_deref_mut(),
    ) {
        return None;
    }
    for j in 0..n {
        a[j * n..j * n + n].copy_from_slice(&h[j * ld..j * ld + n]);
    }
    if !(wr.iter().all(|v| v.is_finite()) && wi.iter().all(|v| v.is_finite())) {
        return None;
    }
    Some(RealSchur { t: a, wr, wi, q })
}

/// The eigenvalues of the upper Hessenberg column-major `n x n` matrix `h` (consumed) by the
/// double-shift QR iteration alone (no reduction; the entries below the subdiagonal are
/// ignored), with at most `max_sweeps` sweeps: `T` in `t` (only its diagonal blocks unless
/// `want_t`), no `Q`. `None` when the cap is reached or a value is not
/// finite.
#[cfg(test)]
pub(crate) fn hessenberg_schur(
    mut a: Vec<f64>,
    n: usize,
    max_sweeps: usize,
    want_t: bool,
) -> Option<RealSchur> {
    assert_eq!(a.len(), n * n, "hessenberg_schur: buffer of the wrong size");
    let ld = n | 1;
    let mut h = vec![0.0; ld * n];
    for j in 0..n {
        h[j * ld..j * ld + n].copy_from_slice(&a[j * n..j * n + n]);
    }
    let mut wr = vec![0.0; n];
    let mut wi = vec![0.0; n];
    if !hqr(&mut h, n, ld, want_t, max_sweeps, &mut wr, &mut wi, None) {
        return None;
    }
    for j in 0..n {
        a[j * n..j * n + n].copy_from_slice(&h[j * ld..j * ld + n]);
    }
    if !(wr.iter().all(|v| v.is_finite()) && wi.iter().all(|v| v.is_finite())) {
        return None;
    }
    Some(RealSchur {
        t: a,
        wr,
        wi,
        q: None,
    })
}

/// The Householder reflector of LAPACK's `dlarfg` for `x = [alpha, rest]`: returns `(beta,
/// tau)` and overwrites `rest` with `v[1..]` so that `(I - tau v v^T) x = beta e_1`, `v[0] = 1`.
pub(crate) fn reflector(alpha: f64, rest: &mut [f64]) -> (f64, f64) {
    let scale = rest.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return (alpha, 0.0);
    }
    let sum: f64 = rest.iter().map(|v| (v / scale) * (v / scale)).sum();
    let xnorm = scale * sum.sqrt();
    let beta = -alpha.hypot(xnorm).copysign(alpha);
    let tau = (beta - alpha) / beta;
    let inv = 1.0 / (alpha - beta);
    for v in rest.iter_mut() {
        *v *= inv;
    }
    (beta, tau)
}

/// `2^-500`: the entries of a sweep's 2- or 3-vector whose tail reaches it and whose largest
/// is at most [`SQUARES_SAFE_MAX`] have a sum of squares that neither overflows nor loses the
/// tail to underflow.
const SQUARES_SAFE_MIN: f64 = f64::from_bits((1023 - 500) << 52);
/// `2^500` (see [`SQUARES_SAFE_MIN`]).
const SQUARES_SAFE_MAX: f64 = f64::from_bits((1023 + 500) << 52);

/// `dlarfg` for the 2- or 3-vectors of the QR sweeps (`v[..nr]`): `v[0]` becomes `beta`,
/// `v[1..nr]` the reflector's tail; returns `tau`.
///
/// When the entries lie within `[SQUARES_SAFE_MIN, SQUARES_SAFE_MAX]` (always, but for
/// matrices near the limits of the floating-point range) `|beta| = sqrt(v0^2 + v1^2 + v2^2)`
/// directly, correctly rounded but for an ulp or two, as `hypot` is, without its cost (a
/// library call per reflector, several per cent of an N = 64 solve) or the scaling of
/// [`reflector`]; otherwise by [`reflector`].
fn small_reflector(v: &mut [f64; 3], nr: usize) -> f64 {
    let alpha = v[0];
    let x2 = if nr == 3 { v[2] } else { 0.0 };
    let tail = v[1].abs().max(x2.abs());
    if tail >= SQUARES_SAFE_MIN && tail.max(alpha.abs()) <= SQUARES_SAFE_MAX {
        let beta = -(alpha * alpha + v[1] * v[1] + x2 * x2)
            .sqrt()
            .copysign(alpha);
        let tau = (beta - alpha) / beta;
        let inv = 1.0 / (alpha - beta);
        v[1] *= inv;
        if nr == 3 {
            v[2] *= inv;
        }
        v[0] = beta;
        return tau;
    }
    let (beta, tau) = reflector(v[0], &mut v[1..nr]);
    v[0] = beta;
    tau
}

/// Reduces the column-major `h` (leading dimension `ld`) to upper Hessenberg form in place by
/// faer's Householder reduction (`faer::linalg::evd::hessenberg`, blocked and vectorised),
/// zeroing the entries below the subdiagonal; accumulates the orthogonal factor into `q`
/// (the identity on entry) when given.
fn hessenberg(h: &mut [f64], n: usize, ld: usize, q: Option<&mut [f64]>) {
    use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
    use faer::linalg::{evd::hessenberg as hess, householder};
    use faer::reborrow::{Reborrow, ReborrowMut};
    use faer::{Conj, MatMut, Par};
    if n < 3 {
        return;
    }
    let bs = faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n - 1, n - 1);
    let mut factor = faer::Mat::<f64>::zeros(bs, n - 1);
    let mut params: faer::Spec<hess::HessenbergParams, f64> = Default::default();
    // faer takes its unblocked path while n^2 < blocking_threshold.
    params.blocking_threshold = FAER_BLOCKED_MIN * FAER_BLOCKED_MIN;
    let req = StackReq::any_of(&[
        hess::hessenberg_in_place_scratch::<f64>(n, bs, Par::Seq, params),
        householder::apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(
            n - 1,
            bs,
            n - 1,
        ),
    ]);
    let mut buf = MemBuffer::new(req);
    let stack = MemStack::new(&mut buf);
    let mut a = MatMut::from_column_major_slice_with_stride_mut(h, n, n, ld);
    hess::hessenberg_in_place(a.rb_mut(), factor.as_mut(), Par::Seq, stack, params);
    if let Some(q) = q {
        let mut qm = MatMut::from_column_major_slice_mut(q, n, n);
        householder::apply_block_householder_sequence_on_the_right_in_place_with_conj(
            a.rb().submatrix(1, 0, n - 1, n - 1),
            factor.as_ref(),
            Conj::No,
            qm.rb_mut().submatrix_mut(1, 1, n - 1, n - 1),
            Par::Seq,
            stack,
        );
    }
    for j in 0..n {
        for i in j + 2..n {
            h[i + j * ld] = 0.0;
        }
    }
}

/// Reduces the column-major `a` (leading dimension `ld`) to upper Hessenberg form in place by
/// Householder reflectors
/// (LAPACK's `dgehd2`), zeroing the entries below the subdiagonal; accumulates the reflectors
/// into `q` (`q <- q P_i`) when given.
fn hessenberg_householder(a: &mut [f64], n: usize, ld: usize, mut q: Option<&mut [f64]>) {
    let mut v = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.saturating_sub(2) {
        let col = i * ld;
        let len = n - i - 1;
        let (beta, tau) = {
            let (head, tail) = a[col + i + 1..col + n].split_at_mut(1);
            reflector(head[0], tail)
        };
        if tau == 0.0 {
            continue;
        }
        // v = [1, a[i+2.., i]] on rows i+1..n; column i becomes (beta, 0, ...).
        v[0] = 1.0;
        v[1..len].copy_from_slice(&a[col + i + 2..col + n]);
        a[col + i + 1] = beta;
        a[col + i + 2..col + n].fill(0.0);
        let v = &v[..len];
        // From the right on all rows: A[:, i+1..] -= tau (A[:, i+1..] v) v^T.
        apply_right(a, ld, n, i + 1, v, tau, &mut w);
        // From the left on rows i+1..: A[i+1.., j] -= tau v (v . A[i+1.., j]).
        for j in i + 1..n {
            let c = &mut a[j * ld + i + 1..j * ld + n];
            let s: f64 = c.iter().zip(v).map(|(x, y)| x * y).sum();
            let s = tau * s;
            for (x, y) in c.iter_mut().zip(v) {
                *x -= s * y;
            }
        }
        if let Some(q) = q.as_deref_mut() {
            apply_right(q, n, n, i + 1, v, tau, &mut w);
        }
    }
}

/// `m[0..rows, first..first + v.len()] -= tau (m[..] v) v^T` for column-major `m` of leading
/// dimension `ld`, with the workspace `w` (length at least `rows`).
fn apply_right(
    m: &mut [f64],
    ld: usize,
    rows: usize,
    first: usize,
    v: &[f64],
    tau: f64,
    w: &mut [f64],
) {
    let w = &mut w[..rows];
    w.fill(0.0);
    for (jj, &vj) in v.iter().enumerate() {
        let c = &m[(first + jj) * ld..(first + jj) * ld + rows];
        for (x, y) in w.iter_mut().zip(c) {
            *x += vj * y;
        }
    }
    for (jj, &vj) in v.iter().enumerate() {
        let s = tau * vj;
        let c = &mut m[(first + jj) * ld..(first + jj) * ld + rows];
        for (x, y) in c.iter_mut().zip(w.iter()) {
            *x -= s * y;
        }
    }
}

/// The reflectors `block` (order, `v2`, `v3`, `tau`; reflector `r` acting on rows
/// `r, r + 1 (, r + 2)` of the piece) from the left, in order, on the pieces
/// `h[k0..k0 + len, j..j + L]` of `L` columns: the two rows a reflector passes on to the next
/// are carried in registers rather than stored and reloaded.
fn far_columns<const L: usize>(
    h: &mut [f64],
    ld: usize,
    j: usize,
    k0: usize,
    len: usize,
    block: &[(usize, f64, f64, f64)],
) {
    let base = |q: usize| (j + q) * ld + k0;
    let mut a0 = [0.0; L];
    let mut a1 = [0.0; L];
    for q in 0..L {
        a0[q] = h[base(q)];
        a1[q] = h[base(q) + 1];
    }
    for (r, &(nr, v2, v3, t1)) in block.iter().enumerate() {
        let (t2, t3) = (t1 * v2, t1 * v3);
        if nr == 3 {
            for q in 0..L {
                let a2 = h[base(q) + r + 2];
                let sum = a0[q] + v2 * a1[q] + v3 * a2;
                h[base(q) + r] = a0[q] - sum * t1;
                a0[q] = a1[q] - sum * t2;
                a1[q] = a2 - sum * t3;
            }
        } else {
            for q in 0..L {
                let sum = a0[q] + v2 * a1[q];
                h[base(q) + r] = a0[q] - sum * t1;
                a0[q] = a1[q] - sum * t2;
            }
        }
    }
    let r = block.len();
    for q in 0..L {
        h[base(q) + r] = a0[q];
        if r + 1 < len {
            h[base(q) + r + 1] = a1[q];
        }
    }
}

/// Three consecutive columns `k, k+1, k+2` of the column-major `h` (leading dimension `n`),
/// rows `rows`, as disjoint mutable slices.
fn three_columns(
    h: &mut [f64],
    n: usize,
    k: usize,
    rows: std::ops::Range<usize>,
) -> (&mut [f64], &mut [f64], &mut [f64]) {
    let (c0, rest) = h[k * n..(k + 3) * n].split_at_mut(n);
    let (c1, c2) = rest.split_at_mut(n);
    (&mut c0[rows.clone()], &mut c1[rows.clone()], &mut c2[rows])
}

/// Two consecutive columns `k, k+1` of `h`, rows `rows`, as disjoint mutable slices.
fn two_columns(
    h: &mut [f64],
    n: usize,
    k: usize,
    rows: std::ops::Range<usize>,
) -> (&mut [f64], &mut [f64]) {
    let (c0, c1) = h[k * n..(k + 2) * n].split_at_mut(n);
    (&mut c0[rows.clone()], &mut c1[rows])
}

/// `(x, y) <- (c x + s y, c y - s x)` elementwise (BLAS `drot`).
fn rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    for (a, b) in x.iter_mut().zip(y.iter_mut()) {
        let t = c * *a + s * *b;
        *b = c * *b - s * *a;
        *a = t;
    }
}

/// `drot` on rows `r, r + 1` of `h` over the columns `cols`.
fn rotate_rows(h: &mut [f64], n: usize, r: usize, cols: std::ops::Range<usize>, c: f64, s: f64) {
    for j in cols {
        let (a, b) = (h[r + j * n], h[r + 1 + j * n]);
        h[r + j * n] = c * a + s * b;
        h[r + 1 + j * n] = c * b - s * a;
    }
}

/// The standard form of a real `2 x 2` block `[[a, b], [c, d]]` (LAPACK's `dlanv2`): returns
/// the new `(a, b, c, d)`, the eigenvalues `(rt1r, rt1i, rt2r, rt2i)` and the rotation
/// `(cs, sn)` with `[[a, b], [c, d]]_new = R^T [[a, b], [c, d]] R`, `R = [[cs, -sn], [sn, cs]]`.
#[allow(clippy::type_complexity)]
pub(crate) fn standardize(a: f64, b: f64, c: f64, d: f64) -> ([f64; 4], [f64; 4], (f64, f64)) {
    const MULTPL: f64 = 4.0;
    let eps = f64::EPSILON;
    // dlamch('S') = f64::MIN_POSITIVE; SAFMN2 = 2^int(log2(safmin / eps) / 2).
    let safmn2 = 2f64.powi(((f64::MIN_POSITIVE / eps).log2() / 2.0) as i32);
    let safmx2 = 1.0 / safmn2;
    let (mut a, mut b, mut c, mut d) = (a, b, c, d);
    let (mut cs, mut sn) = (1.0, 0.0);
    if c == 0.0 {
    } else if b == 0.0 {
        // Swap rows and columns.
        cs = 0.0;
        sn = 1.0;
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && b.signum() != c.signum() {
    } else {
        let temp = a - d;
        let mut p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * b.signum() * c.signum();
        let scale = p.abs().max(bcmax);
        let mut z = (p / scale) * p + (bcmax / scale) * bcmis;
        if z >= MULTPL * eps {
            // Real eigenvalues.
            z = p + (scale.sqrt() * z.sqrt()).copysign(p);
            a = d + z;
            d -= (bcmax / z) * bcmis;
            let tau = c.hypot(z);
            cs = z / tau;
            sn = c / tau;
            b -= c;
            c = 0.0;
        } else {
            // Complex or (almost) equal real eigenvalues: make the diagonal equal.
            let mut sigma = b + c;
            let mut temp = temp;
            for _ in 0..=20 {
                let scale = temp.abs().max(sigma.abs());
                if scale >= safmx2 {
                    sigma *= safmn2;
                    temp *= safmn2;
                    continue;
                }
                if scale <= safmn2 {
                    sigma *= safmx2;
                    temp *= safmx2;
                    continue;
                }
                break;
            }
            p = 0.5 * temp;
            let tau = sigma.hypot(temp);
            cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            sn = -(p / (tau * cs)) * if sigma >= 0.0 { 1.0 } else { -1.0 };
            let (aa, bb) = (a * cs + b * sn, -a * sn + b * cs);
            let (cc, dd) = (c * cs + d * sn, -c * sn + d * cs);
            a = aa * cs + cc * sn;
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            d = -bb * sn + dd * cs;
            let temp = 0.5 * (a + d);
            a = temp;
            d = temp;
            if c != 0.0 {
                if b != 0.0 {
                    if b.signum() == c.signum() {
                        // Real eigenvalues: reduce to upper triangular form.
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        p = (sab * sac).copysign(c);
                        let tau = 1.0 / (b + c).abs().sqrt();
                        a = temp + p;
                        d = temp - p;
                        b -= c;
                        c = 0.0;
                        let cs1 = sab * tau;
                        let sn1 = sac * tau;
                        let t = cs * cs1 - sn * sn1;
                        sn = cs * sn1 + sn * cs1;
                        cs = t;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                    let t = cs;
                    cs = -sn;
                    sn = t;
                }
            }
        }
    }
    let (rt1i, rt2i) = if c == 0.0 {
        (0.0, 0.0)
    } else {
        let im = b.abs().sqrt() * c.abs().sqrt();
        (im, -im)
    };
    ([a, b, c, d], [a, rt1i, d, rt2i], (cs, sn))
}

/// LAPACK's `dlahqr` on the upper Hessenberg column-major `h` (leading dimension `ld`,
/// `ilo = 0`, `ihi = n - 1`), with
/// at most `max_sweeps` double-shift sweeps in all: the eigenvalues into `wr`, `wi`, and `h`
/// overwritten by `T` (its diagonal blocks only unless `want_t`), `z <- z Q` when given.
/// `false` when the cap is reached.
#[allow(clippy::too_many_arguments)] // dlahqr's own argument list
fn hqr(
    h: &mut [f64],
    n: usize,
    ld: usize,
    want_t: bool,
    max_sweeps: usize,
    wr: &mut [f64],
    wi: &mut [f64],
    mut z: Option<&mut [f64]>,
) -> bool {
    if n == 0 {
        return true;
    }
    let at = |i: usize, j: usize| i + j * ld;
    // Clear out the trash below the subdiagonal.
    for j in 0..n.saturating_sub(3) {
        h[at(j + 2, j)] = 0.0;
        h[at(j + 3, j)] = 0.0;
    }
    if n >= 3 {
        h[at(n - 1, n - 3)] = 0.0;
    }
    let ulp = f64::EPSILON;
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ulp);
    let (mut i1, mut i2) = (0, n - 1);
    let mut sweeps = 0;
    let mut kdefl = 0;
    let mut i = n - 1;
    // The reflectors of one block of a sweep: (order, v2, v3, tau).
    let mut block = [(0usize, 0.0, 0.0, 0.0); SWEEP_BLOCK];
    loop {
        let mut l = 0;
        // Iterate on the active window l..=i until a block of order 1 or 2 splits off.
        loop {
            // A single negligible subdiagonal entry.
            let mut k = i;
            while k > l {
                let hkk1 = h[at(k, k - 1)].abs();
                if hkk1 <= smlnum {
                    break;
                }
                let mut tst = h[at(k - 1, k - 1)].abs() + h[at(k, k)].abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h[at(k - 1, k - 2)].abs();
                    }
                    if k + 1 < n {
                        tst += h[at(k + 1, k)].abs();
                    }
                }
                if hkk1 <= ulp * tst {
                    let hk1k = h[at(k - 1, k)].abs();
                    let ab = hkk1.max(hk1k);
                    let ba = hkk1.min(hk1k);
                    let hkk = h[at(k, k)].abs();
                    let diff = (h[at(k - 1, k - 1)] - h[at(k, k)]).abs();
                    let aa = hkk.max(diff);
                    let bb = hkk.min(diff);
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[at(l, l - 1)] = 0.0;
            }
            if l + 1 >= i {
                break;
            }
            if sweeps == max_sweeps {
                return false;
            }
            sweeps += 1;
            kdefl += 1;
            if !want_t {
                i1 = l;
                i2 = i;
            }
            // Shifts: the trailing 2 x 2 block's eigenvalues, or an exceptional shift.
            let (mut h11, mut h12, mut h21, mut h22);
            if kdefl % (2 * EXCEPTIONAL_SHIFT_PERIOD) == 0 {
                let s = h[at(i, i - 1)].abs() + h[at(i - 1, i - 2)].abs();
                h11 = EXCEPTIONAL_DIAGONAL * s + h[at(i, i)];
                h12 = EXCEPTIONAL_OFF_DIAGONAL * s;
                h21 = s;
                h22 = h11;
            } else if kdefl % EXCEPTIONAL_SHIFT_PERIOD == 0 {
                let s = h[at(l + 1, l)].abs() + h[at(l + 2, l + 1)].abs();
                h11 = EXCEPTIONAL_DIAGONAL * s + h[at(l, l)];
                h12 = EXCEPTIONAL_OFF_DIAGONAL * s;
                h21 = s;
                h22 = h11;
            } else {
                h11 = h[at(i - 1, i - 1)];
                h21 = h[at(i, i - 1)];
                h12 = h[at(i - 1, i)];
                h22 = h[at(i, i)];
            }
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i);
            if s == 0.0 {
                (rt1r, rt1i, rt2r, rt2i) = (0.0, 0.0, 0.0, 0.0);
            } else {
                h11 /= s;
                h21 /= s;
                h12 /= s;
                h22 /= s;
                let tr = 0.5 * (h11 + h22);
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    // A complex conjugate pair.
                    rt1r = tr * s;
                    rt2r = rt1r;
                    rt1i = rtdisc * s;
                    rt2i = -rt1i;
                } else {
                    // Real shifts: the one nearer h22, twice.
                    let (a, b) = (tr + rtdisc, tr - rtdisc);
                    let r = if (a - h22).abs() <= (b - h22).abs() {
                        a
                    } else {
                        b
                    } * s;
                    (rt1r, rt2r) = (r, r);
                    (rt1i, rt2i) = (0.0, 0.0);
                }
            }
            // Two consecutive small subdiagonal entries: where the sweep starts.
            let mut v = [0.0; 3];
            let mut m = i - 2;
            loop {
                let hmm = h[at(m, m)];
                let mut h21s = h[at(m + 1, m)];
                let s = (hmm - rt2r).abs() + rt2i.abs() + h21s.abs();
                h21s /= s;
                v[0] =
                    h21s * h[at(m, m + 1)] + (hmm - rt1r) * ((hmm - rt2r) / s) - rt1i * (rt2i / s);
                v[1] = h21s * (hmm + h[at(m + 1, m + 1)] - rt1r - rt2r);
                v[2] = h21s * h[at(m + 2, m + 1)];
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                v[0] /= s;
                v[1] /= s;
                v[2] /= s;
                if m == l {
                    break;
                }
                let h00 = h[at(m, m - 1)].abs() * (v[1].abs() + v[2].abs());
                let h01 = v[0].abs()
                    * (h[at(m - 1, m - 1)].abs() + hmm.abs() + h[at(m + 1, m + 1)].abs());
                if h00 <= ulp * h01 {
                    break;
                }
                m -= 1;
            }
            // The double-shift sweep: chase the bulge from row m to the bottom of the window,
            // in blocks of reflectors. A block's reflectors are applied from the left at once
            // to the columns right of the bulge's reach (those no reflector of the block reads
            // or transforms from the right), one contiguous piece of each column at a time,
            // instead of a row triple across all columns per reflector: every entry sees the
            // same operations in the same order, so the result is the same bit for bit.
            let mut k0 = m;
            while k0 < i {
                let kend = (k0 + SWEEP_BLOCK).min(i);
                let near_end = (kend + 1).min(i2);
                for k in k0..kend {
                    let nr = 3.min(i - k + 1);
                    if k > m {
                        v[..nr].copy_from_slice(&h[at(k, k - 1)..at(k, k - 1) + nr]);
                    }
                    let t1 = small_reflector(&mut v, nr);
                    if k > m {
                        h[at(k, k - 1)] = v[0];
                        h[at(k + 1, k - 1)] = 0.0;
                        if k + 1 < i {
                            h[at(k + 2, k - 1)] = 0.0;
                        }
                    } else if m > l {
                        // LAPACK's form of h(k, k-1) = -h(k, k-1) (safe when v[1], v[2]
                        // underflow).
                        h[at(k, k - 1)] *= 1.0 - t1;
                    }
                    let v2 = v[1];
                    let t2 = t1 * v2;
                    let v3 = if nr == 3 { v[2] } else { 0.0 };
                    let t3 = t1 * v3;
                    block[k - k0] = (nr, v2, v3, t1);
                    if nr == 3 {
                        // From the left: rows k..k+2, columns k..=near_end.
                        for j in k..=near_end {
                            let c = &mut h[at(k, j)..at(k, j) + 3];
                            let sum = c[0] + v2 * c[1] + v3 * c[2];
                            c[0] -= sum * t1;
                            c[1] -= sum * t2;
                            c[2] -= sum * t3;
                        }
                        // From the right: columns k..k+2, rows i1..=min(k+3, i).
                        let (c0, c1, c2) = three_columns(h, ld, k, i1..(k + 3).min(i) + 1);
                        for ((x, y), w) in c0.iter_mut().zip(c1.iter_mut()).zip(c2.iter_mut()) {
                            let sum = *x + v2 * *y + v3 * *w;
                            *x -= sum * t1;
                            *y -= sum * t2;
                            *w -= sum * t3;
                        }
                        if let Some(z) = z.as_deref_mut() {
                            let (c0, c1, c2) = three_columns(z, n, k, 0..n);
                            for ((x, y), w) in c0.iter_mut().zip(c1.iter_mut()).zip(c2.iter_mut()) {
                                let sum = *x + v2 * *y + v3 * *w;
                                *x -= sum * t1;
                                *y -= sum * t2;
                                *w -= sum * t3;
                            }
                        }
                    } else if nr == 2 {
                        for j in k..=near_end {
                            let c = &mut h[at(k, j)..at(k, j) + 2];
                            let sum = c[0] + v2 * c[1];
                            c[0] -= sum * t1;
                            c[1] -= sum * t2;
                        }
                        let (c0, c1) = two_columns(h, ld, k, i1..i + 1);
                        for (x, y) in c0.iter_mut().zip(c1.iter_mut()) {
                            let sum = *x + v2 * *y;
                            *x -= sum * t1;
                            *y -= sum * t2;
                        }
                        if let Some(z) = z.as_deref_mut() {
                            let (c0, c1) = two_columns(z, n, k, 0..n);
                            for (x, y) in c0.iter_mut().zip(c1.iter_mut()) {
                                let sum = *x + v2 * *y;
                                *x -= sum * t1;
                                *y -= sum * t2;
                            }
                        }
                    }
                }
                // The block's reflectors from the left on the far columns, rows k0..=last,
                // four columns at a time (independent chains the processor overlaps).
                let last = (kend + 1).min(i);
                let len = last - k0 + 1;
                let reflectors = &block[..kend - k0];
                let mut j = near_end + 1;
                while j + 4 <= i2 + 1 {
                    far_columns::<4>(h, ld, j, k0, len, reflectors);
                    j += 4;
                }
                while j <= i2 {
                    far_columns::<1>(h, ld, j, k0, len, reflectors);
                    j += 1;
                }
                k0 = kend;
            }
        }
        if l == i {
            // One eigenvalue has converged.
            wr[i] = h[at(i, i)];
            wi[i] = 0.0;
        } else {
            // A 2 x 2 block: its standard form and eigenvalues.
            let p = i - 1;
            let (blk, ev, (cs, sn)) =
                standardize(h[at(p, p)], h[at(p, i)], h[at(i, p)], h[at(i, i)]);
            h[at(p, p)] = blk[0];
            h[at(p, i)] = blk[1];
            h[at(i, p)] = blk[2];
            h[at(i, i)] = blk[3];
            (wr[p], wi[p], wr[i], wi[i]) = (ev[0], ev[1], ev[2], ev[3]);
            if want_t {
                // The rest of T: rows p, i right of the block, columns p, i above it.
                rotate_rows(h, ld, p, i + 1..n, cs, sn);
                let (c0, c1) = two_columns(h, ld, p, 0..p);
                rotate(c0, c1, cs, sn);
            }
            if let Some(z) = z.as_deref_mut() {
                let (c0, c1) = two_columns(z, n, p, 0..n);
                rotate(c0, c1, cs, sn);
            }
        }
        kdefl = 0;
        if l == 0 {
            return true;
        }
        i = l - 1;
    }
}
