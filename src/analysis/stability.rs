//! Linear stability of steady swimming: eigenvalues with an iteration cap, a robust verdict and
//! the growth rate.
//!
//! # Structure used
//! `v_x` decouples exactly from the linearisation (its row and column of `A` vanish), giving the
//! *structural zero eigenvalue*: the family of equilibria parametrised by the speed `U`. It is
//! removed analytically; the remaining `2N x 2N` matrix `A'` is the one analysed. The system is
//! conservative, so the spectrum of `A'` is symmetric under `lambda -> -lambda` and under
//! conjugation: *stable* can only mean every eigenvalue on the imaginary axis (marginal, linear
//! stability).
//!
//! # What is certain: the sign of `det A'`
//! `det A' = prod(-mu_i)` over the `N` roots `mu = lambda^2` of the characteristic polynomial,
//! so `det A' < 0` proves an odd number of real pairs: a divergence, however slow. Its sign is
//! read from the inertia of the symmetric amended-potential stiffness [`StaticStiffness`]
//! (`sign det A' = (-1)^N sign det S`, derived there), whose eigenvalues a symmetric solver
//! computes to `~N eps |S|` (Weyl); so the sign is certified away from a band of that width
//! about each zero, and for uniform `k` the zeros themselves are the eigenvalues of a
//! symmetric `(N - 1) x (N - 1)` matrix (the only places a divergence boundary can be). This
//! is what [`crate::boundary::KLine::judge`] and [`spectrum`] use; the matrix-only entry points
//! ([`analyze_reduced`], [`analyze`]) have no witness and rely on the eigenvalues alone.
//!
//! # Deciding "on the axis"
//! A backward-stable eigensolver returns the exact eigenvalues of `A' + E` with
//! `|E| ~ eps |A'|`. A simple eigenvalue then moves by `O(eps |A'| cond)`, but at a collision
//! (divergence at 0, or a Krein collision of two imaginary pairs: flutter) the eigenvalue is
//! defective and moves by `O(sqrt(eps |A'| gamma))`, so a bare `Re(lambda) > tol` test draws
//! ragged boundaries. Instead, eigenvalues closer than [`CLUSTER_RADIUS`]` * |A'|` are grouped,
//! and a pair `{l1, l2}` is judged by its symmetric functions, which are smooth: the centre
//! `c = (l1 + l2)/2` and `d^2 = ((l1 - l2)/2)^2`. A pair on the axis has `Re c = 0`, `d^2 <= 0`;
//! a pair that left it has `d^2 > 0` (flutter if `Im c != 0`, divergence if `c = 0`).
//!
//! The rounding of `d^2` is judged against the pair itself, not against `|A'|^2` (which grows
//! like `N^4` while the slow modes that decide long chains do not): to first order it is
//! `|E| (gamma + |l1 - l2|)`, with `gamma` the pair's coupling in the computed Schur form
//! (`schur_coupling`), and the computed `Im d^2` (exactly 0 for a pair symmetric about the
//! axis) measures it a posteriori. So `d^2` counts as zero only below
//! [`PAIR_TOLERANCE_FACTOR`]` * sqrt(dim) * eps * s * (gamma + |l1 - l2|)` (and at least
//! [`PAIR_NOISE_FACTOR`]` * |Im d^2|`). A pair at the origin whose `d^2` is within that
//! rounding (a divergence pair being born) is decided by the certified sign of `det A'`:
//! it is real exactly when the real pairs seen elsewhere leave the parity of `det A'` odd.
//!
//! Tolerances (all scaled by `s`, the Frobenius norm of `A'` after Parlett-Reinsch balancing,
//! which bounds the backward error of the Schur form computed from it: the Hessenberg
//! reduction and the double-shift QR iteration of `crate::analysis::schur` are orthogonal
//! similarity transforms with deflations below `eps` times the neighbouring diagonal, so the
//! computed eigenvalues are exact for a matrix within `~ dim eps s` of the balanced `A'`,
//! measured at N = 1..64 below `0.4 dim eps s`): simple eigenvalues are
//! on the axis when `|Re lambda| <= `[`LINEAR_TOLERANCE`]` * s` (their mirror `-conj(lambda)` is
//! farther than the cluster radius, so they are on the axis up to their own rounding);
//! pairs as above, never looser than `Re d^2 <= `[`QUADRATIC_TOLERANCE_FACTOR`]` * dim * eps * s^2`.
//! Clusters of three or more (only at degenerate points such as `k = 0`) use
//! `(factor * dim * eps)^(1/m) * s`.
//!
//! # What remains uncertain
//! A flutter pair whose growth rate `g` has `g^2 = d^2` below the pair tolerance is called
//! stable: growth rates below ~`sqrt(eps s gamma)` (1e-6 to 1e-5 for N = 2..64), i.e. a band
//! of `k` on the unstable side of each flutter end whose width, measured at N = 2..64 and
//! listed in `RELIABILITY.md`, is below 1e-9 relative up to N = 32 and ~1e-8 at N = 64. Divergence
//! ends are certain beyond the witness band (~1e-12 relative). Interval ends never come from
//! the verdict alone: see [`crate::boundary`].

use crate::dynamics::Dynamics;
use crate::error::{Error, Result};
use crate::free_chain::FreeChain;
use crate::kinematics::{OMEGA, VX, VY, theta_dot};
use crate::linearize::Linearization;
use crate::params::Model;
use nalgebra::{Complex, DMatrix};

/// Double-shift QR sweeps the Schur decomposition may take per row of the matrix before giving
/// up (LAPACK's `dlahqr` allows 30 per eigenvalue; this is generous).
pub const EIGEN_ITERATIONS_PER_ROW: usize = 100;

/// Eigenvalues closer than this, relative to `|A'|_F`, are judged together as a cluster.
///
/// Rounding splits a defective double eigenvalue by about `sqrt(eps |A'| |coupling|)`, at most
/// ~`sqrt(eps) |A'|` = 1.5e-8 `|A'|`; the radius leaves a factor of ~70 above that. It must not be
/// much larger: for long chains `|A'|_F` is in the thousands while the slow modes that decide
/// stability are ~1e-2 apart, and a radius of 1e-4 `|A'|_F` once chained a divergent pair with
/// its neighbours into one cluster and called it stable. With this radius an unclustered
/// eigenvalue has condition at most ~`1 / CLUSTER_RADIUS`, so its rounding error is at most
/// ~`eps / CLUSTER_RADIUS` = 2.2e-10 relative, below [`LINEAR_TOLERANCE`].
pub const CLUSTER_RADIUS: f64 = 1e-6;

/// Largest `|Re lambda| / |A'|_F` of a simple eigenvalue still counted as on the axis (4.5 times
/// the worst rounding error of an unclustered eigenvalue, see [`CLUSTER_RADIUS`]).
pub const LINEAR_TOLERANCE: f64 = 1e-9;

/// `d^2` of a pair counts as zero when `|d^2| <= factor * dim * eps * |A'|_F^2`: `dim * eps * s^2`
/// bounds the backward error of the Schur form, and the factor absorbs the balancing and the
/// accumulated rotations.
pub const QUADRATIC_TOLERANCE_FACTOR: f64 = 1e3;

/// `d^2` of a pair counts as zero when `|d^2| <= PAIR_TOLERANCE_FACTOR * sqrt(dim) * eps * |A'| *
/// (gamma + |l1 - l2|)`, `gamma` the pair's coupling in the Schur form (first-order bound on
/// the rounding of `d^2`, see `schur_coupling`; measured errors of `d^2` near collisions at
/// N = 2..64 are at or below `eps |A'| gamma`, so the factor leaves a margin of ~2 sqrt(dim)).
/// It is never looser than the norm-wide bound
/// [`QUADRATIC_TOLERANCE_FACTOR`]` * dim * eps * |A'|^2`.
pub const PAIR_TOLERANCE_FACTOR: f64 = 2.0;

/// `d^2` of a pair symmetric about the imaginary axis (two pairs on it, or two members of a
/// quartet) is real; its computed imaginary part is rounding, an a-posteriori measure of the
/// error of `d^2`. The pair tolerance is never below this multiple of it.
pub const PAIR_NOISE_FACTOR: f64 = 4.0;

/// The sign of `det A'` read from the inertia of [`StaticStiffness`] is certain when every
/// eigenvalue of `S` is farther from 0 than `WITNESS_TOLERANCE_FACTOR * N * eps * |S|_F`
/// (Weyl's theorem bounds the error of a symmetric eigen-solve by `~N eps |S|`; the factor is
/// a margin for forming `S`).
pub const WITNESS_TOLERANCE_FACTOR: f64 = 1e2;

/// `W = H - B_y B_y^T / s00` is used only when `|s00| > STATIC_CONDITION_LIMIT * |S|_F`;
/// otherwise (b near 1, where `m1 = m2`) the sign of `det A'` comes from `S` itself.
pub const STATIC_CONDITION_LIMIT: f64 = 1e-6;

/// The outcome of the linear stability test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Every eigenvalue on the imaginary axis.
    Stable,
    /// The fastest-growing mode is a real eigenvalue (a static buckling).
    Divergence,
    /// The fastest-growing mode is a complex pair (an oscillation of growing amplitude).
    Flutter,
}

impl Verdict {
    /// Every verdict, by [`Verdict::code`]: the one list of them that the bulk arrays' codes,
    /// the maps' counts, the figures' legends and the page (`defaults()`'s `verdicts`) follow.
    pub const ALL: [Verdict; 3] = [Verdict::Stable, Verdict::Divergence, Verdict::Flutter];

    /// `"stable"`, `"divergence"` or `"flutter"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Stable => "stable",
            Verdict::Divergence => "divergence",
            Verdict::Flutter => "flutter",
        }
    }

    /// Code used in bulk arrays and in a spectrum's `verdict_code`: the verdict's index in
    /// [`Verdict::ALL`] (0 stable, 1 divergence, 2 flutter).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Whether this verdict is [`Verdict::Stable`].
    pub fn is_stable(self) -> bool {
        self == Verdict::Stable
    }
}

/// The spectrum of the linearisation and what it means.
#[derive(Debug, Clone)]
pub struct Spectrum {
    /// All 2N + 1 eigenvalues of `A`, the structural zero included (as an exact 0), sorted by
    /// decreasing real part then decreasing imaginary part. Eigenvalues judged to be on the
    /// imaginary axis have their (rounding-level) real part set to exactly 0.
    pub eigenvalues: Vec<Complex<f64>>,
    /// `max Re(lambda)`, judged as described in the module docs; exactly 0 when stable.
    pub growth_rate: f64,
    /// The verdict.
    pub verdict: Verdict,
    /// `|A'|_F` after balancing, the scale of the tolerances.
    pub scale: f64,
    /// A bound on the error of `growth_rate`, where it was estimated (`None` otherwise, and
    /// for a stable verdict, whose uncertainty is that of the tolerances above): for the dense
    /// solve the first-order bound `dim eps |A'|_F kappa` with `kappa` the condition number of
    /// the fastest eigenvalue ([`estimate_growth_error`]), for the free chain's closed form the
    /// rounding of its roots ([`crate::free_chain::FreeChain::growth_error`]). The free chain's
    /// eigenvalue condition numbers grow exponentially with N and fall with `k`
    /// (`docs/model.md` section 4a): where this bound is not small against `growth_rate`,
    /// neither the growth rate nor the kind of the verdict is known (its instability is).
    pub growth_error: Option<f64>,
}

impl Spectrum {
    /// Index in [`Spectrum::eigenvalues`] of the structural zero (the family of equilibria
    /// parametrised by the speed, always an eigenvalue), stored as an exact 0.
    pub fn structural_zero(&self) -> Option<usize> {
        self.eigenvalues
            .iter()
            .position(|z| z.re == 0.0 && z.im == 0.0)
    }

    /// The eigenvalues without the structural zero, `[re, im]`.
    pub fn nonzero_eigenvalues(&self) -> Vec<[f64; 2]> {
        let zero = self.structural_zero();
        (0..self.eigenvalues.len())
            .filter(|&i| Some(i) != zero)
            .map(|i| [self.eigenvalues[i].re, self.eigenvalues[i].im])
            .collect()
    }
}

/// `sign(det a) |det a|^(1/dim)` from an LU factorisation: continuous, zero exactly where an
/// eigenvalue is 0 (a divergence), and finite for large matrices where `det a` itself would
/// overflow or underflow. The smooth test function of divergence ends (the decoupled chain's
/// determinant zeros in [`crate::limit::determinant_zeros`], the beam's in
/// [`crate::continuum::Beam::determinant_test`]).
pub fn root_determinant(a: DMatrix<f64>) -> f64 {
    let dim = a.nrows() as f64;
    let lu = a.lu();
    let u = lu.u();
    let mut sign = if lu.p().determinant::<f64>() < 0.0 {
        -1.0
    } else {
        1.0
    };
    let mut log = 0.0;
    for i in 0..u.nrows() {
        let d = u[(i, i)];
        if d == 0.0 {
            return 0.0;
        }
        if d < 0.0 {
            sign = -sign;
        }
        log += d.abs().ln();
    }
    sign * (log / dim).exp()
}

/// Removes the decoupled `v_x` row and column from the full Jacobian.
pub fn reduce(a: &DMatrix<f64>) -> DMatrix<f64> {
    a.clone().remove_row(VX).remove_column(VX)
}

/// Eigenvalues of a real square matrix, after Parlett-Reinsch balancing, by the real Schur
/// form (Householder-Hessenberg reduction and LAPACK's double-shift QR iteration, backward
/// stable: the exact eigenvalues of the balanced matrix plus `E`, `|E|_F ~ dim eps` times its
/// norm) with an iteration cap ([`EIGEN_ITERATIONS_PER_ROW`] sweeps per row): non-convergence
/// (or a non-finite input) is an error, never a hang or a NaN.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    Ok(eigenvalues_and_scale(a)?.0)
}

/// [`eigenvalues`] and the Frobenius norm of the balanced matrix the Schur form was computed
/// from: the backward error is `eps` times that norm, which for stiff chains (large `k`) is
/// tens of times smaller than `|A'|_F`, so it is the scale the verdict's tolerances use.
pub fn eigenvalues_and_scale(a: &DMatrix<f64>) -> Result<(Vec<Complex<f64>>, f64)> {
    let (ev, scale, _) = schur_eigenvalues(a, false)?;
    Ok((ev, scale))
}

/// The eigenvalues in the order of the diagonal of the real Schur form `T` (a 2 x 2 block
/// gives two consecutive ones), the balanced norm, and `T` itself: the whole of it when
/// `want_t`, else only its diagonal blocks (see [`schur_form`]; the eigenvalues are the same
/// bit for bit either way).
fn schur_eigenvalues(
    a: &DMatrix<f64>,
    want_t: bool,
) -> Result<(Vec<Complex<f64>>, f64, DMatrix<f64>)> {
    schur_eigenvalues_capped(a, EIGEN_ITERATIONS_PER_ROW * a.nrows(), want_t)
}

/// [`schur_eigenvalues`] with the cap `max_iterations` on the QR sweeps of every attempt.
fn schur_eigenvalues_capped(
    a: &DMatrix<f64>,
    max_iterations: usize,
    want_t: bool,
) -> Result<(Vec<Complex<f64>>, f64, DMatrix<f64>)> {
    let n = a.nrows();
    if n == 0 {
        return Ok((Vec::new(), 0.0, DMatrix::zeros(0, 0)));
    }
    let fail = Error::EigenNoConvergence {
        size: n,
        max_iterations,
    };
    if !a.iter().all(|v| v.is_finite()) {
        return Err(fail);
    }
    // Should the iteration stagnate on a particular matrix (LAPACK's exceptional shifts make
    // that rare), the same spectrum is sought, each attempt with the cap, from the balanced
    // matrix, the original, and their transposes; only if all stagnate is it an error.
    let mut balanced = a.clone();
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
    let scale = balanced.norm();
    for attempt in 0..4 {
        let m = match attempt {
            0 => balanced.clone(),
            1 => a.clone(),
            2 => balanced.transpose(),
            _ => a.transpose(),
        };
        if let Some((t, ev)) = schur_form(m, max_iterations, want_t) {
            return Ok((ev, scale, t));
        }
    }
    Err(fail)
}

/// The real Schur form `T` of `m` (upper quasi-triangular, `m = Q T Q^T` with `Q` orthogonal,
/// its `2 x 2` blocks in standard form) and its eigenvalues in the order of its diagonal, by
/// Householder reduction to Hessenberg form and LAPACK's double-shift QR iteration
/// ([`crate::analysis::schur`]: backward stable, `T` is the exact Schur form of `m + E` with
/// `|E|_F ~ dim eps |m|_F`), with at most `max_sweeps` sweeps; `Q` is not accumulated (the
/// verdict never uses it). `None` when the cap is reached.
///
/// Without `want_t` (LAPACK's `dhseqr` with `WANTT = false`) every transformation is applied
/// to the active window only: the iterations, the diagonal blocks of `T` and the eigenvalues
/// are the same bit for bit, while the entries of `T` outside its diagonal blocks are left
/// incomplete. That saves about a quarter of the work of the sweeps.
fn schur_form(
    m: DMatrix<f64>,
    max_sweeps: usize,
    want_t: bool,
) -> Option<(DMatrix<f64>, Vec<Complex<f64>>)> {
    let n = m.nrows();
    let s = crate::analysis::schur::real_schur(m.data.into(), n, max_sweeps, want_t, false)?;
    let ev =
        s.wr.iter()
            .zip(&s.wi)
            .map(|(&re, &im)| Complex::new(re, im))
            .collect();
    Some((DMatrix::from_vec(n, n, s.t), ev))
}

/// The amended-potential stiffness of steady swimming: the symmetric `N x N` matrix whose
/// determinant has the sign of `det A'`, so that its inertia (counted by a symmetric
/// eigen-solve, accurate to `eps |S|` by Weyl's theorem) certifies the parity of the number
/// of real eigenvalue pairs.
///
/// # Derivation
/// Write `D'` (the reduced force side of `C dx_dot = D dx`, `v_x` removed) in the variables
/// `(Omega, v_y, theta_dot, theta)`. Its `theta` rows are `dtheta_dot_j`, so expanding the
/// determinant along them removes the `theta_dot` columns (a column permutation of sign
/// `(-1)^(N-1)`); the `v_y` row is then `(-P_xe, 0, ..., 0)`, and expanding along it leaves
///
/// ```text
/// det D' = (-1)^N P_xe det S,     S = [ N (m2 - m1)   B_y^T        ]
///                                     [ B_y           H - diag(k)  ]
/// ```
///
/// with `P_xe = N m1 U` the equilibrium momentum, `B_y,j = d^2 T / dtheta_j dv_y` and
/// `H_jl = d^2 T / dtheta_j dtheta_l` (the `v_y` column and the shape block of the `p_theta`
/// rows of `D`, which are symmetric because they are second derivatives of `T`, and the
/// `Omega` row of `D` carries `-U B_y` in the `theta` columns). `S` is the Hessian of the
/// amended potential in `(v_y, theta)`: `det S = 0` exactly where a neighbouring steadily
/// swimming bent shape exists. Since `A' = C'^-1 D'` with `C' = blockdiag(M0', I)` symmetric
/// positive definite, `sign det A' = (-1)^N sign det S`, and `det A' = prod(-mu_i)` over the
/// `N` roots `mu = lambda^2` of the characteristic polynomial, so `det A' < 0` proves an odd
/// number of real pairs: divergence, whatever the rounding of the eigenvalues.
///
/// For uniform `k`, with `s00 = N (m2 - m1) != 0`, `det S(k) = s00 det(W - k I)` with
/// `W = H - B_y B_y^T / s00`: `det A'(k)` vanishes exactly at the eigenvalues of the symmetric
/// `(N - 1) x (N - 1)` matrix `W` ([`StaticStiffness::divergence_stiffnesses`]), the only
/// places where a divergence boundary of uniform stiffness can lie.
#[derive(Debug, Clone)]
pub struct StaticStiffness {
    /// `S` at zero stiffness.
    s0: DMatrix<f64>,
    /// Eigenvalues of `W`, ascending, and `|W|` (the scale of their rounding), when `s00` is
    /// not negligible.
    w: Option<(Vec<f64>, f64)>,
    links: usize,
}

impl StaticStiffness {
    /// Extracts `S` from the linearisation `lin` (paper reference link or any other) whose
    /// joint stiffnesses are `stiffness` (length N - 1); the stiffness is added back so that
    /// the stored matrix is the zero-stiffness one.
    pub fn from_linearization(lin: &Linearization, stiffness: &[f64]) -> Self {
        let dim = lin.d.nrows();
        let links = (dim - 1) / 2;
        let joints = links - 1;
        let nu = links + 2;
        let mut s0 = DMatrix::zeros(links, links);
        s0[(0, 0)] = -lin.d[(OMEGA, VY)];
        for j in 0..joints {
            let bj = lin.d[(theta_dot(j), VY)];
            s0[(0, 1 + j)] = bj;
            s0[(1 + j, 0)] = bj;
            for l in 0..joints {
                // Symmetrised: the two entries are the same second derivative of T.
                s0[(1 + j, 1 + l)] =
                    0.5 * (lin.d[(theta_dot(j), nu + l)] + lin.d[(theta_dot(l), nu + j)]);
            }
            s0[(1 + j, 1 + j)] += stiffness.get(j).copied().unwrap_or(0.0);
        }
        let w = (joints > 0).then(|| Self::w_eigenvalues(&s0)).flatten();
        StaticStiffness { s0, w, links }
    }

    /// The static stiffness of the geometry of `model` (its stiffness is ignored), with the
    /// paper's reference link.
    pub fn new(model: &Model) -> Result<Self> {
        let zero_k = (model.links() > 1).then_some(crate::params::Stiffness::Uniform(0.0));
        let bare = model.with_stiffness(zero_k)?;
        let lin = Linearization::at_equilibrium(&Dynamics::with_default_reference(&bare)?);
        Ok(Self::from_linearization(&lin, &[]))
    }

    fn w_eigenvalues(s0: &DMatrix<f64>) -> Option<(Vec<f64>, f64)> {
        let n = s0.nrows();
        let s00 = s0[(0, 0)];
        let by = s0.view((1, 0), (n - 1, 1)).clone_owned();
        let h = s0.view((1, 1), (n - 1, n - 1)).clone_owned();
        let rank_one = (&by * by.transpose()) / s00;
        let scale = h.norm() + rank_one.norm();
        // With s00 negligible (b near 1, where m1 = m2) W is ill-conditioned: use S itself.
        if s00.abs().is_nan() || s00.abs() <= STATIC_CONDITION_LIMIT * s0.norm() {
            return None;
        }
        let w = h - rank_one;
        let eig = nalgebra::linalg::SymmetricEigen::try_new(
            w,
            f64::EPSILON,
            EIGEN_ITERATIONS_PER_ROW * n,
        )?;
        let mut ev: Vec<f64> = eig.eigenvalues.iter().copied().collect();
        if !ev.iter().all(|v| v.is_finite()) {
            return None;
        }
        ev.sort_by(f64::total_cmp);
        Some((ev, scale))
    }

    /// `S` for joint stiffnesses `k` (length N - 1).
    pub fn matrix(&self, k: &[f64]) -> DMatrix<f64> {
        let mut s = self.s0.clone();
        for (j, kj) in k.iter().enumerate() {
            s[(1 + j, 1 + j)] -= kj;
        }
        s
    }

    /// The uniform stiffnesses at which `det A'` vanishes (eigenvalues of `W`), ascending; empty
    /// when `W` is not available (one link, or `m1 ~ m2`).
    pub fn divergence_stiffnesses(&self) -> &[f64] {
        self.w.as_ref().map(|(ev, _)| ev.as_slice()).unwrap_or(&[])
    }

    /// The sign of `det A'` (`1.0` or `-1.0`) at joint stiffnesses `k`, when it is certain: every
    /// eigenvalue of `S(k)` farther from 0 than [`WITNESS_TOLERANCE_FACTOR`]` * N * eps * |S|_F`
    /// (the bound of Weyl's theorem on its rounding, with a margin). `None` on a boundary.
    pub fn determinant_sign(&self, k: &[f64]) -> Option<f64> {
        let s = self.matrix(k);
        let n = s.nrows();
        let tol = WITNESS_TOLERANCE_FACTOR * n as f64 * f64::EPSILON * s.norm();
        let eig = nalgebra::linalg::SymmetricEigen::try_new(
            s,
            f64::EPSILON,
            EIGEN_ITERATIONS_PER_ROW * n,
        )?;
        let mut negative = 0;
        for &v in eig.eigenvalues.iter() {
            if v.is_nan() || v.abs() <= tol {
                return None;
            }
            negative += usize::from(v < 0.0);
        }
        Some(if (self.links + negative).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        })
    }

    /// As [`StaticStiffness::determinant_sign`] for the same `k` at every joint: `O(N)` from the
    /// eigenvalues of `W` when they are available and decisive, else by `S(k)` itself.
    pub fn determinant_sign_uniform(&self, k: f64) -> Option<f64> {
        if let Some((ev, scale)) = &self.w {
            let n = ev.len() + 1;
            let tol = WITNESS_TOLERANCE_FACTOR * n as f64 * f64::EPSILON * (scale + k.abs());
            if ev.iter().all(|&l| (l - k).abs() > tol) {
                // det S = s00 prod (l_i - k).
                let above = ev.iter().filter(|&&l| l < k).count();
                let s00_negative = usize::from(self.s0[(0, 0)] < 0.0);
                let parity = self.links + above + s00_negative;
                return Some(if parity.is_multiple_of(2) { 1.0 } else { -1.0 });
            }
        }
        self.determinant_sign(&vec![k; self.links - 1])
    }
}

/// Analyses the full Jacobian `A` (size 2N + 1) at the equilibrium.
pub fn analyze(a: &DMatrix<f64>) -> Result<Spectrum> {
    analyze_with(a, None)
}

/// As [`analyze`], with a certified sign of `det A'` (see [`StaticStiffness`]) to rely on.
pub fn analyze_with(a: &DMatrix<f64>, determinant_sign: Option<f64>) -> Result<Spectrum> {
    let reduced = reduce(a);
    let mut spectrum = analyze_reduced_with(&reduced, determinant_sign)?;
    spectrum.eigenvalues.push(Complex::new(0.0, 0.0));
    sort_eigenvalues(&mut spectrum.eigenvalues);
    Ok(spectrum)
}

fn sort_eigenvalues(ev: &mut [Complex<f64>]) {
    ev.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
}

/// Analyses the reduced `2N x 2N` matrix `A'` (the structural zero removed).
pub fn analyze_reduced(a: &DMatrix<f64>) -> Result<Spectrum> {
    analyze_reduced_with(a, None)
}

/// The diagonal range of the Schur block holding eigenvalue `i` (see [`schur_eigenvalues`]).
fn schur_block(t: &DMatrix<f64>, i: usize) -> (usize, usize) {
    let n = t.nrows();
    if i > 0 && t[(i, i - 1)] != 0.0 {
        (i - 1, i)
    } else if i + 1 < n && t[(i + 1, i)] != 0.0 {
        (i, i + 1)
    } else {
        (i, i)
    }
}

/// The coupling `gamma` of eigenvalues `i` and `j` in the Schur form `T`: the off-diagonal part
/// of their block when they share one, else the Frobenius norm of the block of `T` coupling
/// the earlier block to the later. Rounding `E` (`|E| ~ eps |A'|`) moves the pair's
/// `d^2 = ((l1 - l2) / 2)^2` by about `|E| (gamma + |l1 - l2|)` (first order in the local
/// `2 x 2` problem `[[a, gamma], [e, b]]`, `d^2 = ((a - b) / 2)^2 + gamma e`).
fn schur_coupling(t: &DMatrix<f64>, i: usize, j: usize) -> f64 {
    let (bi, bj) = (schur_block(t, i), schur_block(t, j));
    if bi == bj {
        let (r, c) = bi;
        return t[(r, c)].abs().max(t[(c, r)].abs());
    }
    let (first, second) = if bi.0 < bj.0 { (bi, bj) } else { (bj, bi) };
    t.view(
        (first.0, second.0),
        (first.1 - first.0 + 1, second.1 - second.0 + 1),
    )
    .norm()
}

/// As [`analyze_reduced`], with a certified sign of `det A'` (see
/// [`StaticStiffness::determinant_sign`]): a negative sign proves a divergence, so such a
/// matrix is never called stable, and its growth rate is refined at the origin.
pub fn analyze_reduced_with(a: &DMatrix<f64>, determinant_sign: Option<f64>) -> Result<Spectrum> {
    judge_reduced(a, determinant_sign, false)
}

/// [`analyze_reduced_with`] from the diagonal blocks of the Schur form `T`, computing the whole
/// `T` only for a pair of two blocks (whose coupling lies outside them); or from the whole `T`
/// from the start when `whole_schur` (the reference of
/// `tests::diagonal_blocks_give_the_verdicts_of_the_whole_schur_form`).
fn judge_reduced(
    a: &DMatrix<f64>,
    determinant_sign: Option<f64>,
    mut whole_schur: bool,
) -> Result<Spectrum> {
    let (mut ev, scale, mut schur) = schur_eigenvalues(a, whole_schur)?;
    let n = ev.len();
    let scale = scale.max(f64::MIN_POSITIVE);
    let tol_lin = LINEAR_TOLERANCE * scale;
    let rounding = QUADRATIC_TOLERANCE_FACTOR * (n.max(1) as f64) * f64::EPSILON;
    let tol_quad = rounding * scale * scale;
    let radius = CLUSTER_RADIUS * scale;
    let mut undecided_at_origin: Vec<(Vec<usize>, f64)> = Vec::new();

    // Union-find of eigenvalues closer than `radius`.
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    // Only eigenvalues whose imaginary parts are within `radius` can be: in the order of the
    // imaginary part, each is compared with the following ones up to that distance (the same
    // pairs, in O(n log n) plus their number rather than O(n^2)). The imaginary part, not the
    // real one: where the verdict matters most nearly every eigenvalue is on the axis, all
    // their real parts within `radius` of each other, while their frequencies are spread. The
    // distance (a `hypot`) is taken only when the real parts are within `radius` as well.
    let mut by_im: Vec<usize> = (0..n).collect();
    by_im.sort_by(|&x, &y| ev[x].im.total_cmp(&ev[y].im));
    for (p, &i) in by_im.iter().enumerate() {
        for &j in &by_im[p + 1..] {
            if ev[j].im - ev[i].im > radius {
                break;
            }
            if (ev[j].re - ev[i].re).abs() <= radius && (ev[i] - ev[j]).norm() <= radius {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                parent[ri] = rj;
            }
        }
    }
    let mut clusters: Vec<Vec<usize>> = Vec::new();
    let mut index_of_root = vec![usize::MAX; n];
    for i in 0..n {
        let r = root(&mut parent, i);
        if index_of_root[r] == usize::MAX {
            index_of_root[r] = clusters.len();
            clusters.push(Vec::new());
        }
        clusters[index_of_root[r]].push(i);
    }

    // The fastest growth seen and whether its mode is real.
    let mut worst = (0.0_f64, false);
    let consider = |worst: &mut (f64, bool), g: f64, real: bool| {
        if g > 0.0 && g > worst.0 {
            *worst = (g, real);
        }
    };
    for members in &clusters {
        if let [i] = members.as_slice() {
            // A simple eigenvalue: its mirror image -conj(lambda) is farther than `radius`,
            // so it is on the axis up to its own rounding (at most ~eps / CLUSTER_RADIUS).
            let z = ev[*i];
            if z.re.abs() <= tol_lin {
                ev[*i].re = 0.0;
            } else {
                consider(&mut worst, z.re, z.im.abs() <= tol_lin);
            }
            continue;
        }
        let values: Vec<Complex<f64>> = members.iter().map(|&i| ev[i]).collect();
        let max_re = values
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        let mean_im = values.iter().map(|z| z.im).sum::<f64>() / values.len() as f64;
        if let [l1, l2] = values.as_slice() {
            // A pair, judged by its symmetric functions c and d^2, accurate to
            // ~eps |A'| (gamma + |l1 - l2|) (see `schur_coupling`) where l1 and l2 themselves
            // are only accurate to ~sqrt(eps |A'| gamma).
            let c = (l1 + l2) * 0.5;
            let half = (l1 - l2) * 0.5;
            let d2 = half * half;
            if !whole_schur && schur_block(&schur, members[0]) != schur_block(&schur, members[1]) {
                // Their coupling lies outside the diagonal blocks: the whole of `T` (the same
                // iterations, hence the same blocks and eigenvalues, bit for bit).
                schur = schur_eigenvalues(a, true)?.2;
                whole_schur = true;
            }
            let gamma = schur_coupling(&schur, members[0], members[1]);
            let tol_quad = (PAIR_TOLERANCE_FACTOR
                * (n as f64).sqrt()
                * f64::EPSILON
                * scale
                * (gamma + (l1 - l2).norm()))
            .max(PAIR_NOISE_FACTOR * d2.im.abs())
            .min(tol_quad);
            let split = if d2.im.abs() <= tol_quad {
                if d2.re > tol_quad { d2.re.sqrt() } else { 0.0 }
            } else {
                d2.sqrt().re.abs()
            };
            let g = c.re + split;
            let real = c.im.abs() <= tol_lin;
            if real && c.re.abs() <= tol_lin && d2.im.abs() <= tol_quad && d2.re.abs() <= tol_quad {
                // A pair at the origin within rounding: real (divergent) or on the axis, as
                // the certified sign of det A' decides once every other cluster is judged.
                undecided_at_origin.push((members.clone(), d2.re.abs().sqrt()));
                continue;
            }
            if c.re.abs() <= tol_lin && split == 0.0 {
                for &i in members {
                    ev[i].re = 0.0;
                }
            } else {
                consider(&mut worst, g, real);
            }
            continue;
        }
        let m = values.len() as f64;
        let tol_m = rounding.powf(1.0 / m) * scale;
        if values.iter().all(|z| z.re.abs() <= tol_m) {
            for &i in members {
                ev[i].re = 0.0;
            }
        } else {
            consider(&mut worst, max_re, mean_im.abs() <= tol_m);
        }
    }
    // Real pairs seen, each counted once (the member with Re > 0).
    let undecided: Vec<usize> = undecided_at_origin
        .iter()
        .flat_map(|(m, _)| m.iter().copied())
        .collect();
    let real_pairs = (0..n)
        .filter(|i| !undecided.contains(i))
        .filter(|&i| ev[i].re > tol_lin && ev[i].im.abs() <= tol_lin)
        .count();
    let mut divergent_at_origin = false;
    if let Some(sign) = determinant_sign {
        // det A' = prod(-mu): its sign is (-1)^(number of real pairs). An undecided pair at the
        // origin is divergent exactly when the pairs seen elsewhere leave the parity odd.
        let odd = sign < 0.0;
        let seen_odd = real_pairs % 2 == 1;
        if let [(_, r)] = undecided_at_origin.as_slice() {
            divergent_at_origin = odd != seen_odd;
            if divergent_at_origin {
                consider(&mut worst, r.max(f64::MIN_POSITIVE), true);
            }
        } else if odd && !seen_odd && worst.0 == 0.0 {
            // The proof of a real pair outweighs what rounding left of it: the pair nearest
            // the origin.
            let mut near: Vec<usize> = (0..n).collect();
            near.sort_by(|&x, &y| ev[x].norm().total_cmp(&ev[y].norm()));
            let r = near.first().map(|&i| ev[i].norm()).unwrap_or(0.0);
            consider(&mut worst, r.max(f64::MIN_POSITIVE), true);
        }
    }
    for (members, r) in &undecided_at_origin {
        for (j, &i) in members.iter().enumerate() {
            ev[i] = if divergent_at_origin {
                Complex::new(if j == 0 { *r } else { -r }, 0.0)
            } else {
                Complex::new(0.0, if j == 0 { *r } else { -r })
            };
        }
    }
    let (growth, worst_is_real) = worst;
    let verdict = if growth == 0.0 {
        Verdict::Stable
    } else if worst_is_real {
        Verdict::Divergence
    } else {
        Verdict::Flutter
    };
    sort_eigenvalues(&mut ev);
    Ok(Spectrum {
        eigenvalues: ev,
        growth_rate: growth,
        verdict,
        scale,
        growth_error: None,
    })
}

/// The spectrum of steady swimming for `model` (paper reference link, unit speed), with the
/// sign of `det A'` certified by [`StaticStiffness`] and the bound on the growth rate's error
/// of [`estimate_growth_error`].
///
/// A free chain (every joint stiffness zero, decoupled added mass) takes its eigenvalues from
/// the closed form of [`crate::free_chain`]: its dense eigenvalues are rounding for long chains.
pub fn spectrum(model: &Model) -> Result<Spectrum> {
    let dynamics = Dynamics::with_default_reference(model)?;
    let lin = Linearization::at_equilibrium(&dynamics);
    let a = lin.jacobian()?;
    if FreeChain::applies(model) {
        let mut s = free_chain_spectrum(&FreeChain::new(model)?, &reduce(&a));
        s.eigenvalues.push(Complex::new(0.0, 0.0));
        sort_eigenvalues(&mut s.eigenvalues);
        return Ok(s);
    }
    let sign = StaticStiffness::from_linearization(&lin, model.stiffness())
        .determinant_sign(&{ model.stiffness().to_vec() });
    let mut s = analyze_with(&a, sign)?;
    estimate_growth_error(&reduce(&a), &mut s)?;
    Ok(s)
}

/// The spectrum of the reduced `A'` of the free chain `free` from its closed form
/// ([`FreeChain::eigenvalues`], exact to the rounding of a few quadratics' roots, where the
/// dense eigenvalues of a long chain are not: see [`crate::free_chain`]). The eigenvalues are
/// the `2N` values `+-sqrt(mu)` (no structural zero), exactly on the axis for every real
/// `mu <= 0`; the growth rate is `max Re sqrt(mu)`, a divergence when that mode is real;
/// `scale` is `|A'|_F` after balancing, as for the dense test (`reduced` is `A'` itself, used
/// only for that norm).
pub fn free_chain_spectrum(free: &FreeChain, reduced: &DMatrix<f64>) -> Spectrum {
    let mut balanced = reduced.clone();
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
    let (growth_rate, real) = free.growth();
    let verdict = if growth_rate == 0.0 {
        Verdict::Stable
    } else if real {
        Verdict::Divergence
    } else {
        Verdict::Flutter
    };
    Spectrum {
        eigenvalues: free.eigenvalues(),
        growth_rate,
        verdict,
        scale: balanced.norm(),
        growth_error: (growth_rate > 0.0).then(|| free.growth_error()),
    }
}

/// Sets `s.growth_error` (when it is `None` and the verdict unstable) to the first-order bound
/// `dim eps |B|_F kappa` on the error of the growth rate of the dense solve of `reduced`
/// (`A'`, whose spectrum `s` is): `B` is `A'` after Parlett-Reinsch balancing (the matrix the
/// Schur form is computed from, exact for `B + E`, `|E|_F <~ dim eps |B|_F`, module docs) and
/// `kappa = |x| |w| / |w^T x|` the condition number of the fastest eigenvalue `lambda` in it,
/// `x` and `w` its right and left eigenvectors (`B x = lambda x`, `B^T w = lambda w`) from two
/// steps of inverse iteration each. First order only: where it is not small against the
/// growth rate the computed eigenvalue may be anywhere within a much larger region (the free
/// chain's ring of rounding, `docs/model.md` section 4a), so read it as "not known" there.
/// Two complex LU factorisations of size 2N: the maps do not pay for it.
pub fn estimate_growth_error(reduced: &DMatrix<f64>, s: &mut Spectrum) -> Result<()> {
    if s.growth_error.is_some() || s.verdict.is_stable() {
        return Ok(());
    }
    let Some(lambda) = s
        .eigenvalues
        .iter()
        .copied()
        .max_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)))
    else {
        return Ok(());
    };
    let mut balanced = reduced.clone();
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
    let n = balanced.nrows();
    let scale = balanced.norm().max(f64::MIN_POSITIVE);
    // The shift is moved off the computed eigenvalue by a relative 1e-10 of the norm, so that
    // the factorisation is not exactly singular; inverse iteration still converges to the
    // eigenvector of the eigenvalue nearest the shift.
    let shift = lambda + Complex::new(1e-10 * scale, 1e-10 * scale);
    let vector = |m: DMatrix<f64>| -> Option<nalgebra::DVector<Complex<f64>>> {
        let shifted = DMatrix::from_fn(n, n, |r, c| {
            Complex::new(m[(r, c)], 0.0)
                - if r == c {
                    shift
                } else {
                    Complex::new(0.0, 0.0)
                }
        });
        let lu = shifted.lu();
        let mut x = nalgebra::DVector::from_fn(n, |i, _| Complex::new(1.0 + (i % 7) as f64, 0.5));
        for _ in 0..3 {
            x = lu.solve(&x)?;
            let norm = x.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return None;
            }
            x /= Complex::new(norm, 0.0);
        }
        Some(x)
    };
    let (Some(x), Some(w)) = (vector(balanced.clone()), vector(balanced.transpose())) else {
        s.growth_error = Some(f64::INFINITY);
        return Ok(());
    };
    let overlap = w
        .iter()
        .zip(x.iter())
        .map(|(a, b)| a * b)
        .sum::<Complex<f64>>();
    let kappa = 1.0 / overlap.norm();
    let bound = n as f64 * f64::EPSILON * scale * kappa;
    s.growth_error = Some(if bound.is_finite() {
        bound
    } else {
        f64::INFINITY
    });
    Ok(())
}

/// The growth rate of a single rigid ellipse moving along its major axis, from the closed form
/// `sigma = U sqrt((m2 - m1) m1 / (m2 J))` (real for `b < 1`; 0 otherwise). Used as a check.
pub fn rigid_ellipse_growth_rate(b: f64) -> f64 {
    let i = crate::params::Inertia::of_ellipse(b);
    let s = (i.m2 - i.m1) * i.m1 / (i.m2 * i.j);
    if s > 0.0 { s.sqrt() } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linearize;

    #[test]
    fn rigid_ellipse() {
        for &b in &[0.05, 0.2, 0.5, 0.9] {
            let s = spectrum(&Model::new(1, b, None).unwrap()).unwrap();
            assert_eq!(s.verdict, Verdict::Divergence, "b = {b}");
            let sigma = rigid_ellipse_growth_rate(b);
            assert!((s.growth_rate - sigma).abs() < 1e-12 * sigma, "b = {b}");
        }
        for &b in &[1.1, 2.0, 5.0] {
            let s = spectrum(&Model::new(1, b, None).unwrap()).unwrap();
            assert_eq!(s.verdict, Verdict::Stable, "b = {b}");
        }
    }

    #[test]
    fn nonconvergence_and_nan_are_errors() {
        let mut a = DMatrix::<f64>::identity(4, 4);
        a[(0, 1)] = f64::NAN;
        assert!(matches!(
            eigenvalues(&a),
            Err(Error::EigenNoConvergence { size: 4, .. })
        ));
        // Non-convergence: the Jacobian of the three-link run needs several Francis sweeps, so
        // a cap of one iteration stops every attempt; the error names the cap, and the same
        // matrix converges under the real cap.
        let model = Model::uniform(3, 0.2, 0.8).unwrap();
        let a = reduce(&linearize::jacobian(&model).unwrap());
        let e = schur_eigenvalues_capped(&a, 1, false).unwrap_err();
        assert_eq!(
            e,
            Error::EigenNoConvergence {
                size: 6,
                max_iterations: 1
            }
        );
        assert!(
            e.to_string().contains("did not converge in 1 iterations"),
            "{e}"
        );
        assert_eq!(eigenvalues(&a).unwrap().len(), 6);
    }

    #[test]
    fn schur_fallback_recovers_a_stagnating_case() {
        // nalgebra's Schur iteration stagnates on the balanced form of this Jacobian; the
        // fallback chain must still deliver its spectrum, symmetric under lambda -> -lambda.
        let model = Model::uniform(3, 0.81, 0.31).unwrap();
        let a = reduce(&linearize::jacobian(&model).unwrap());
        let ev = eigenvalues(&a).unwrap();
        assert_eq!(ev.len(), 6);
        for z in &ev {
            let partner = ev
                .iter()
                .map(|w| (w + z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(partner < 1e-6, "{z} has no -lambda partner");
        }
    }

    #[test]
    fn static_stiffness_gives_the_determinant_of_a_reduced() {
        // det D' = (-1)^N P_xe det S exactly, so det A' / det S = (-1)^N P_xe / det C' and the
        // sign of det A' follows from the inertia of S; for uniform k, det S vanishes exactly
        // at the eigenvalues of W.
        for (links, b, k) in [
            (2, 0.2, 0.3),
            (3, 0.2, 0.8),
            (4, 0.3, 5.0),
            (7, 0.6, 2.0),
            (12, 0.2, 9.0),
        ] {
            let model = Model::uniform(links, b, k).unwrap();
            let lin =
                Linearization::at_equilibrium(&Dynamics::with_default_reference(&model).unwrap());
            let st = StaticStiffness::from_linearization(&lin, model.stiffness());
            let s = st.matrix(model.stiffness());
            let d_red = reduce(&lin.d);
            let p_xe = lin.d[(OMEGA, VY)] + lin.c[(VY, VY)];
            let sign = if links % 2 == 0 { 1.0 } else { -1.0 };
            let ratio = d_red.determinant() / (sign * p_xe * s.determinant());
            assert!((ratio - 1.0).abs() < 1e-9, "N={links}: {ratio}");
            let a_red = reduce(&lin.jacobian().unwrap());
            assert_eq!(
                st.determinant_sign(model.stiffness()),
                Some(a_red.determinant().signum())
            );
            assert_eq!(
                st.determinant_sign_uniform(k),
                Some(a_red.determinant().signum())
            );
            for &kd in st.divergence_stiffnesses() {
                let sk = st.matrix(&vec![kd; links - 1]);
                let smallest = sk
                    .symmetric_eigenvalues()
                    .iter()
                    .map(|v| v.abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    smallest < 1e-12 * sk.norm(),
                    "N={links}: {kd} not a zero ({smallest})"
                );
            }
        }
    }

    /// The matrices the Schur tests run on: reduced Jacobians of N = 2..64 (across the stable
    /// window, b = 1, the small-k flutter region and long chains at their stable windows),
    /// each as it is, balanced, and transposed; and random matrices of orders 1..128.
    fn schur_test_matrices() -> Vec<(String, DMatrix<f64>)> {
        let mut out = Vec::new();
        for (links, b, k) in [
            (2, 0.2, 0.4),
            (3, 0.2, 0.8),
            (3, 0.81, 0.31),
            (4, 0.5, 1.2),
            (8, 0.2, 0.5),
            (8, 1.0, 3.0),
            (16, 0.2, 20.0),
            (16, 0.6, 2.0),
            (32, 0.3, 80.0),
            (64, 0.2, 330.0),
            (64, 0.7, 40.0),
        ] {
            let a = reduce(&linearize::jacobian(&Model::uniform(links, b, k).unwrap()).unwrap());
            let mut balanced = a.clone();
            nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
            let name = format!("N = {links}, b = {b}, k = {k}");
            out.push((format!("{name}, transposed"), a.transpose()));
            out.push((name.clone(), a));
            out.push((format!("{name}, balanced"), balanced));
        }
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [1, 2, 3, 5, 9, 20, 41, 77, 128] {
            out.push((format!("random {n}"), DMatrix::from_fn(n, n, |_, _| next())));
        }
        out
    }

    #[test]
    fn schur_form_is_a_backward_stable_real_schur_form() {
        // For every test matrix m: T is upper quasi-triangular with its 2 x 2 blocks in
        // standard form, Q is orthogonal and Q T Q^T = m to a small multiple of dim eps |m|_F
        // (backward stability); the eigenvalues are those of T's diagonal blocks, and without T
        // the diagonal blocks and eigenvalues are the same bit for bit.
        for (name, m) in schur_test_matrices() {
            let n = m.nrows();
            let norm = m.norm();
            let cap = EIGEN_ITERATIONS_PER_ROW * n;
            let s = crate::analysis::schur::real_schur(m.as_slice().to_vec(), n, cap, true, true)
                .unwrap_or_else(|| panic!("{name}: no convergence"));
            let t = DMatrix::from_vec(n, n, s.t.clone());
            let q = DMatrix::from_vec(n, n, s.q.clone().unwrap());
            for j in 0..n {
                for i in j + 2..n {
                    assert_eq!(t[(i, j)], 0.0, "{name}: T({i}, {j})");
                }
            }
            let mut i = 0;
            while i < n {
                if i + 1 < n && t[(i + 1, i)] != 0.0 {
                    assert!(i + 2 >= n || t[(i + 2, i + 1)] == 0.0, "{name}: {i}");
                    assert_eq!(t[(i, i)], t[(i + 1, i + 1)], "{name}: block {i}");
                    assert!(t[(i, i + 1)] * t[(i + 1, i)] < 0.0, "{name}: block {i}");
                    let im = t[(i, i + 1)].abs().sqrt() * t[(i + 1, i)].abs().sqrt();
                    assert_eq!((s.wr[i], s.wi[i]), (t[(i, i)], im), "{name}: {i}");
                    assert_eq!((s.wr[i + 1], s.wi[i + 1]), (t[(i, i)], -im), "{name}");
                    i += 2;
                } else {
                    assert_eq!((s.wr[i], s.wi[i]), (t[(i, i)], 0.0), "{name}: {i}");
                    i += 1;
                }
            }
            let eps = f64::EPSILON;
            let orth = (q.transpose() * &q - DMatrix::<f64>::identity(n, n)).norm();
            assert!(
                orth <= 10.0 * n as f64 * eps,
                "{name}: |Q^T Q - I| = {orth:e}"
            );
            let back = (&q * &t * q.transpose() - &m).norm();
            assert!(
                back <= 10.0 * n as f64 * eps * norm,
                "{name}: |Q T Q^T - m| = {:e} |m|",
                back / norm
            );
            let blocks =
                crate::analysis::schur::real_schur(m.as_slice().to_vec(), n, cap, false, false)
                    .unwrap();
            assert!(
                s.wr.iter()
                    .zip(&blocks.wr)
                    .all(|(x, y)| x.to_bits() == y.to_bits())
                    && s.wi
                        .iter()
                        .zip(&blocks.wi)
                        .all(|(x, y)| x.to_bits() == y.to_bits()),
                "{name}: eigenvalues without T differ"
            );
            let d = DMatrix::from_vec(n, n, blocks.t);
            for i in 0..n {
                if i + 1 < n {
                    assert_eq!(t[(i + 1, i)].to_bits(), d[(i + 1, i)].to_bits(), "{name}");
                }
                assert_eq!(t[(i, i)].to_bits(), d[(i, i)].to_bits(), "{name}");
                if i + 1 < n && t[(i + 1, i)] != 0.0 {
                    assert_eq!(t[(i, i + 1)].to_bits(), d[(i, i + 1)].to_bits(), "{name}");
                }
            }
        }
    }

    #[test]
    fn schur_eigenvalues_have_a_small_backward_error_and_match_nalgebras() {
        // Each computed eigenvalue l is an exact eigenvalue of m + E with
        // |E|_2 = sigma_min(m - l I): that backward error stays below dim eps |m|_F. And the
        // spectrum, sorted and matched one to one, agrees with nalgebra's (`Schur`,
        // `complex_eigenvalues`) within sqrt(dim eps) |m|_F, the worst case of two
        // backward-stable solvers at a defective eigenvalue (a simple eigenvalue agrees far
        // closer; the largest distance seen is printed).
        let mut worst_backward = 0.0_f64;
        let mut worst_distance = 0.0_f64;
        for (name, m) in schur_test_matrices() {
            let n = m.nrows();
            let norm = m.norm();
            let cap = EIGEN_ITERATIONS_PER_ROW * n;
            let (_, ours) = schur_form(m.clone(), cap, false).unwrap();
            let mc = m.map(|v| Complex::new(v, 0.0));
            for z in ours.iter().filter(|z| z.im >= 0.0) {
                let shifted = &mc - DMatrix::<Complex<f64>>::identity(n, n) * *z;
                let sigma = shifted
                    .singular_values()
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min);
                let rel = sigma / (n as f64 * f64::EPSILON * norm);
                worst_backward = worst_backward.max(rel);
                assert!(
                    rel <= 1.0,
                    "{name}: {z} has backward error {rel} dim eps |m|"
                );
            }
            // nalgebra's iteration stagnates on some balanced Jacobians: then on the transpose
            // (the same spectrum).
            let theirs: Vec<Complex<f64>> =
                nalgebra::linalg::Schur::try_new(m.clone(), f64::EPSILON, cap)
                    .or_else(|| nalgebra::linalg::Schur::try_new(m.transpose(), f64::EPSILON, cap))
                    .unwrap_or_else(|| panic!("{name}: nalgebra's Schur does not converge"))
                    .complex_eigenvalues()
                    .iter()
                    .copied()
                    .collect();
            assert_eq!(ours.len(), theirs.len());
            let key = |a: &Complex<f64>, b: &Complex<f64>| {
                a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im))
            };
            let mut ours = ours.clone();
            ours.sort_by(key);
            let mut unused = theirs.clone();
            let bound = (n as f64 * f64::EPSILON).sqrt() * norm;
            for z in &ours {
                let (j, d) = unused
                    .iter()
                    .enumerate()
                    .map(|(j, w)| (j, (w - z).norm()))
                    .min_by(|x, y| x.1.total_cmp(&y.1))
                    .unwrap();
                unused.swap_remove(j);
                worst_distance = worst_distance.max(d / norm);
                assert!(d <= bound, "{name}: {z} is {d:e} from nalgebra's nearest");
            }
        }
        eprintln!(
            "worst backward error {worst_backward:.3} dim eps |m|, worst distance to nalgebra {worst_distance:.3e} |m|"
        );
    }

    #[test]
    fn diagonal_blocks_give_the_verdicts_of_the_whole_schur_form() {
        // At and about the ends of the stable intervals (flutter and divergence collisions,
        // where pairs are judged), and across k, the verdict from the diagonal blocks of T is
        // the one from the whole T, bit for bit.
        let same = |x: &Spectrum, y: &Spectrum| {
            x.verdict == y.verdict
                && x.growth_rate.to_bits() == y.growth_rate.to_bits()
                && x.scale.to_bits() == y.scale.to_bits()
                && x.eigenvalues.len() == y.eigenvalues.len()
                && x.eigenvalues.iter().zip(&y.eigenvalues).all(|(p, q)| {
                    p.re.to_bits() == q.re.to_bits() && p.im.to_bits() == q.im.to_bits()
                })
        };
        let mut pairs_judged = 0;
        for (links, b, k_max) in [
            (3, 0.2, 3.0),
            (3, 0.6, 3.0),
            (8, 0.3, 10.0),
            (16, 0.2, 30.0),
        ] {
            let line = crate::boundary::KLine::new(links, b).unwrap();
            let mut ks: Vec<f64> = (0..=20).map(|i| k_max * i as f64 / 20.0).collect();
            for [lo, hi] in line.stable_intervals(k_max, 64).unwrap() {
                for end in [lo, hi] {
                    for rel in [-1e-6, -1e-9, -1e-12, 0.0, 1e-12, 1e-9, 1e-6] {
                        ks.push(end * (1.0 + rel));
                    }
                }
            }
            for k in ks.into_iter().filter(|&k| k >= 0.0) {
                let a = line.reduced_jacobian(k);
                let sign = line.determinant_sign(k);
                let whole = judge_reduced(&a, sign, true).unwrap();
                let blocks = judge_reduced(&a, sign, false).unwrap();
                assert!(same(&whole, &blocks), "N = {links}, b = {b}, k = {k}");
                // Pairs judged that span two blocks of T (those that need the whole of it).
                let (ev, scale, t) = schur_eigenvalues(&a, false).unwrap();
                let radius = CLUSTER_RADIUS * scale;
                for i in 0..ev.len() {
                    for j in i + 1..ev.len() {
                        if (ev[i] - ev[j]).norm() <= radius
                            && schur_block(&t, i) != schur_block(&t, j)
                        {
                            pairs_judged += 1;
                        }
                    }
                }
            }
        }
        assert!(pairs_judged > 0);
    }

    #[test]
    fn v_x_row_and_column_vanish() {
        let model = Model::uniform(4, 0.3, 0.8).unwrap();
        let a = linearize::jacobian(&model).unwrap();
        assert!(a.row(VX).iter().all(|&v| v == 0.0));
        assert!(a.column(VX).iter().all(|&v| v == 0.0));
    }

    #[test]
    fn a_chain_too_long_for_the_coupled_added_mass_is_an_error_not_a_panic() {
        let model = Model::uniform(32, 0.15, 0.0)
            .unwrap()
            .with_hydro(crate::params::Hydro::Coupled, 0.1)
            .unwrap();
        assert!(spectrum(&model).is_err());
        assert!(StaticStiffness::new(&model).is_err());
        let fluid = model.fluid();
        assert!(crate::boundary::KLine::with_fluid(32, 0.15, fluid).is_err());
    }
}
