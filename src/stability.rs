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
//! # Deciding "on the axis"
//! A backward-stable eigensolver returns the exact eigenvalues of `A' + E` with
//! `|E| ~ eps |A'|`. A simple eigenvalue then moves by `O(eps |A'| cond)`, but at a collision
//! (divergence at 0, or a Krein collision of two imaginary pairs: flutter) the eigenvalue is
//! defective and moves by `O(sqrt(eps) |A'|)`, so a bare `Re(lambda) > tol` test draws ragged
//! boundaries. Instead, eigenvalues closer than [`CLUSTER_RADIUS`]` * |A'|` are grouped, and a
//! pair `{l1, l2}` is judged by its symmetric functions, which are smooth and accurate to
//! `O(eps |A'|^2)`: the centre `c = (l1 + l2)/2` and `d^2 = ((l1 - l2)/2)^2`. A pair on the axis has
//! `Re c = 0`, `d^2 <= 0`; a pair that left it has `d^2 > 0` (flutter if `Im c != 0`, divergence if
//! `c = 0`). So the test `d^2 > tol_quad` is as sharp as the arithmetic allows, and a boundary
//! located with it is accurate to `O(eps)` relative in the parameter.
//!
//! Tolerances (all scaled by `s`, the Frobenius norm of `A'` after Parlett-Reinsch balancing,
//! which bounds the backward error of the Schur form computed from it): simple eigenvalues are on the axis when
//! `|Re lambda| <= `[`LINEAR_TOLERANCE`]` * s`; pairs when additionally
//! `Re d^2 <= `[`QUADRATIC_TOLERANCE_FACTOR`]` * dim * eps * s^2`. Clusters of three or more (only
//! at degenerate points such as `k = 0`) use `(factor * dim * eps)^(1/m) * s`.

use crate::error::{Error, Result};
use crate::kinematics::VX;
use crate::linearize;
use crate::params::Model;
use nalgebra::{Complex, DMatrix};

/// Iterations the Schur decomposition may take per row of the matrix before giving up
/// (LAPACK's `dhseqr` allows 30 per eigenvalue; this is generous).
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
    /// `"stable"`, `"divergence"` or `"flutter"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Stable => "stable",
            Verdict::Divergence => "divergence",
            Verdict::Flutter => "flutter",
        }
    }

    /// Code used in bulk arrays: 0 stable, 1 divergence, 2 flutter.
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
}

/// Removes the decoupled `v_x` row and column from the full Jacobian.
pub fn reduce(a: &DMatrix<f64>) -> DMatrix<f64> {
    a.clone().remove_row(VX).remove_column(VX)
}

/// Eigenvalues of a real square matrix, after Parlett-Reinsch balancing, by the real Schur
/// form with an iteration cap ([`EIGEN_ITERATIONS_PER_ROW`] per row): non-convergence (or a
/// non-finite input) is an error, never a hang or a NaN.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    Ok(eigenvalues_and_scale(a)?.0)
}

/// [`eigenvalues`] and the Frobenius norm of the balanced matrix the Schur form was computed
/// from: the backward error is `eps` times that norm, which for stiff chains (large `k`) is
/// tens of times smaller than `|A'|_F`, so it is the scale the verdict's tolerances use.
pub fn eigenvalues_and_scale(a: &DMatrix<f64>) -> Result<(Vec<Complex<f64>>, f64)> {
    let n = a.nrows();
    if n == 0 {
        return Ok((Vec::new(), 0.0));
    }
    let max_iterations = EIGEN_ITERATIONS_PER_ROW * n;
    let fail = Error::EigenNoConvergence {
        size: n,
        max_iterations,
    };
    if !a.iter().all(|v| v.is_finite()) {
        return Err(fail);
    }
    // nalgebra's Francis iteration occasionally stagnates on a particular matrix (seen here
    // after balancing, near defective eigenvalues). The same spectrum is sought, each attempt
    // with the cap, from the balanced matrix, the original, and their transposes; only if all
    // stagnate is it an error.
    let mut balanced = a.clone();
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
    let scale = balanced.norm();
    let attempts = [
        balanced.clone(),
        a.clone(),
        balanced.transpose(),
        a.transpose(),
    ];
    for m in attempts {
        if let Some(schur) = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, max_iterations) {
            let ev: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
            if ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
                return Ok((ev, scale));
            }
        }
    }
    Err(fail)
}

/// Analyses the full Jacobian `A` (size 2N + 1) at the equilibrium.
pub fn analyze(a: &DMatrix<f64>) -> Result<Spectrum> {
    let reduced = reduce(a);
    let mut spectrum = analyze_reduced(&reduced)?;
    spectrum.eigenvalues.push(Complex::new(0.0, 0.0));
    sort_eigenvalues(&mut spectrum.eigenvalues);
    Ok(spectrum)
}

fn sort_eigenvalues(ev: &mut [Complex<f64>]) {
    ev.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
}

/// Analyses the reduced `2N x 2N` matrix `A'` (the structural zero removed).
pub fn analyze_reduced(a: &DMatrix<f64>) -> Result<Spectrum> {
    let (mut ev, scale) = eigenvalues_and_scale(a)?;
    let n = ev.len();
    let scale = scale.max(f64::MIN_POSITIVE);
    let tol_lin = LINEAR_TOLERANCE * scale;
    let rounding = QUADRATIC_TOLERANCE_FACTOR * (n.max(1) as f64) * f64::EPSILON;
    let tol_quad = rounding * scale * scale;
    let radius = CLUSTER_RADIUS * scale;

    // Union-find of eigenvalues closer than `radius`.
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            if (ev[i] - ev[j]).norm() <= radius {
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

    let mut growth = 0.0_f64;
    let mut worst_is_real = false;
    for members in &clusters {
        let (g, real, on_axis) = match members.as_slice() {
            [i] => {
                let z = ev[*i];
                (z.re, z.im.abs() <= tol_lin, z.re.abs() <= tol_lin)
            }
            [i, j] => {
                let (l1, l2) = (ev[*i], ev[*j]);
                let c = (l1 + l2) * 0.5;
                let half = (l1 - l2) * 0.5;
                let d2 = half * half;
                let split = if d2.im.abs() <= tol_quad {
                    if d2.re > tol_quad { d2.re.sqrt() } else { 0.0 }
                } else {
                    d2.sqrt().re.abs()
                };
                let g = c.re + split;
                (
                    g,
                    c.im.abs() <= tol_lin,
                    c.re.abs() <= tol_lin && split == 0.0,
                )
            }
            many => {
                let m = many.len() as f64;
                let tol_m = rounding.powf(1.0 / m) * scale;
                let g = many
                    .iter()
                    .map(|&i| ev[i].re)
                    .fold(f64::NEG_INFINITY, f64::max);
                let c_im = many.iter().map(|&i| ev[i].im).sum::<f64>() / m;
                let on = many.iter().all(|&i| ev[i].re.abs() <= tol_m);
                (if on { 0.0 } else { g }, c_im.abs() <= tol_m, on)
            }
        };
        if on_axis {
            for &i in members {
                ev[i].re = 0.0;
            }
            continue;
        }
        if g > tol_lin && g > growth {
            growth = g;
            worst_is_real = real;
        }
    }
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
    })
}

/// The spectrum of steady swimming for `model` (paper reference link, unit speed).
pub fn spectrum(model: &Model) -> Result<Spectrum> {
    analyze(&linearize::jacobian(model)?)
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
        assert!(eigenvalues(&a).is_err());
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
    fn v_x_row_and_column_vanish() {
        let model = Model::uniform(4, 0.3, 0.8).unwrap();
        let a = linearize::jacobian(&model).unwrap();
        assert!(a.row(VX).iter().all(|&v| v == 0.0));
        assert!(a.column(VX).iter().all(|&v| v == 0.0));
    }
}
