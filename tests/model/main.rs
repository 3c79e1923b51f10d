//! Integration tests of the model layer (`src/model/`): the articulated-body dynamics against
//! the dense oracle, the coupled added mass against independent solutions, and the model's
//! invariants on random inputs.
#![cfg(not(target_arch = "wasm32"))]

mod articulated_oracle;
mod hydro;
mod invariants;

use linkfish::dynamics::Dynamics;

/// The Jacobian of the right-hand side at the steady-swimming equilibrium (unit speed) by
/// central differences of step `h`, `fd[row][col]`: the independent check of the exact
/// linearisation, for the decoupled and the coupled model alike.
pub(crate) fn central_difference_jacobian(d: &Dynamics, h: f64) -> Vec<Vec<f64>> {
    let x0 = d.equilibrium(1.0);
    let n = x0.len();
    let mut fd = vec![vec![0.0; n]; n];
    for col in 0..n {
        let (mut xp, mut xm) = (x0.clone(), x0.clone());
        xp[col] += h;
        xm[col] -= h;
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        d.rhs(&xp, &mut fp).unwrap();
        d.rhs(&xm, &mut fm).unwrap();
        for row in 0..n {
            fd[row][col] = (fp[row] - fm[row]) / (2.0 * h);
        }
    }
    fd
}
