"""The N-link swimmer's equations of motion in numpy, written the way a scientist would for
scipy.integrate.solve_ivp: an independent port of src/model/kinematics.rs and src/model/dynamics.rs.

Kinematics (links 0..N-1, reference link r = (N - 1) // 2, semi-major axis a = 1): relative
headings phi_{i+1} = phi_i + theta_i; centre velocities in the reference frame by the hinge
recursion c_{i+1} = c_i + a Omega_i e_perp(phi_i) + a Omega_{i+1} e_perp(phi_{i+1}),
Omega_i = Omega + phi_dot_i; link i's body velocity V_i = (Omega_i, c_i . e(phi_i),
c_i . e_perp(phi_i)) = G_i(theta) u, u = (Omega, v_x, v_y, theta_dot_1, ...).

Dynamics: T = 1/2 u^T M(theta) u with M = sum_i G_i^T diag(J, m1, m2) G_i; Kirchhoff for the
rigid motion (Pi_dot = P_x v_y - P_y v_x, P_x_dot = Omega P_y, P_y_dot = -Omega P_x) and
Lagrange for the shape (d/dt p_theta_j = dT/dtheta_j - k_j theta_j), i.e.
M u_dot = F(u, theta) - M_dot u. M_dot u and dT/dtheta use the complex-step method
(f(x + i h v).imag / h, exact to rounding for h = 1e-30), so every evaluation needs one
vectorised kinematics call with N + 2 + (N - 1) columns.

The integrated state is (u, theta, x_r, y_r, alpha_r), as in src/analysis/simulate.rs.
"""

import numpy as np

COMPLEX_STEP = 1e-30


def inertia(b):
    b2 = b * b
    return b + b2, b + 1.0, b * (1.0 + b2) / 4.0 + (1.0 - b2) ** 2 / 8.0


class Chain:
    def __init__(self, links, b, k):
        self.n = links
        self.r = (links - 1) // 2
        self.nu = links + 2
        self.joints = links - 1
        m1, m2, j = inertia(b)
        self.w = np.array([j, m1, m2])
        self.k = np.full(self.joints, float(k))

    def _relative(self, theta, cols):
        """phi_i - phi_r for joint values theta (joints x cols)."""
        n, r = self.n, self.r
        phi = [None] * n
        phi[r] = np.zeros(cols, dtype=theta.dtype)
        for i in range(r + 1, n):
            phi[i] = phi[i - 1] + theta[i - 1]
        for i in range(r - 1, -1, -1):
            phi[i] = phi[i + 1] - theta[i]
        return np.array(phi)

    def link_velocities(self, theta, u):
        """Body velocities (N, 3, cols) for joint angles theta (joints, cols) and reduced
        velocities u (N + 2, cols); both may be complex."""
        n, r = self.n, self.r
        cols = u.shape[1]
        phi = self._relative(theta, cols)
        phid = self._relative(u[3:].astype(theta.dtype), cols)
        s, c = np.sin(phi), np.cos(phi)
        om = u[0] + phid
        tx, ty = -s * om, c * om
        cx = [None] * n
        cy = [None] * n
        cx[r], cy[r] = u[1] + 0 * phi[r], u[2] + 0 * phi[r]
        for i in range(r + 1, n):
            cx[i] = cx[i - 1] + tx[i - 1] + tx[i]
            cy[i] = cy[i - 1] + ty[i - 1] + ty[i]
        for i in range(r - 1, -1, -1):
            cx[i] = cx[i + 1] - tx[i + 1] - tx[i]
            cy[i] = cy[i + 1] - ty[i + 1] - ty[i]
        cx, cy = np.array(cx), np.array(cy)
        return np.stack([om, cx * c + cy * s, cy * c - cx * s], axis=1)

    def _mass(self, g):
        """M = sum_i G_i^T W G_i from g = (N, 3, N + 2) (no conjugation: complex step)."""
        return np.einsum("iac,a,iad->cd", g, self.w, g)

    def mass_matrix(self, theta):
        g = self.link_velocities(
            np.repeat(np.asarray(theta, float)[:, None], self.nu, axis=1), np.eye(self.nu)
        )
        return self._mass(g)

    def kinetic_energy(self, x):
        u, theta = x[: self.nu], x[self.nu : self.nu + self.joints]
        m = self.mass_matrix(theta)
        return 0.5 * u @ m @ u

    def energy(self, x):
        theta = x[self.nu : self.nu + self.joints]
        return self.kinetic_energy(x) + 0.5 * np.sum(self.k * theta * theta)

    def rhs_reduced(self, x):
        """x_dot of the reduced state x = (u, theta)."""
        nu, nj, h = self.nu, self.joints, COMPLEX_STEP
        u, theta = x[:nu], x[nu : nu + nj]
        thd = u[3:]
        # Columns 0..nu-1: G(theta + i h theta_dot) e_c, giving M and h M_dot;
        # columns nu..: V(theta + i h e_j, u), giving T and h dT/dtheta_j.
        th = np.empty((nj, nu + nj), complex)
        th[:, :nu] = (theta + 1j * h * thd)[:, None]
        th[:, nu:] = theta[:, None] + 1j * h * np.eye(nj)
        uu = np.empty((nu, nu + nj))
        uu[:, :nu] = np.eye(nu)
        uu[:, nu:] = u[:, None]
        v = self.link_velocities(th, uu)
        mc = self._mass(v[:, :, :nu])
        m, m_dot = mc.real, mc.imag / h
        dt = 0.5 * np.einsum("iaj,a,iaj->j", v[:, :, nu:], self.w, v[:, :, nu:]).imag / h
        mu = m @ u
        f = -(m_dot @ u)
        f[0] += mu[1] * u[2] - mu[2] * u[1]
        f[1] += u[0] * mu[2]
        f[2] -= u[0] * mu[1]
        f[3:] += dt - self.k * theta
        out = np.empty(nu + nj)
        out[:nu] = np.linalg.solve(m, f)
        out[nu:] = thd
        return out

    def rhs(self, t, y):
        """solve_ivp's right-hand side for y = (u, theta, x_r, y_r, alpha_r)."""
        m = self.nu + self.joints
        out = np.empty_like(y)
        out[:m] = self.rhs_reduced(y[:m])
        s, c = np.sin(y[m + 2]), np.cos(y[m + 2])
        out[m] = c * y[1] - s * y[2]
        out[m + 1] = s * y[1] + c * y[2]
        out[m + 2] = y[0]
        return out

    def initial_state(self, speed, theta0):
        y = np.zeros(self.nu + self.joints + 3)
        y[1] = speed
        y[self.nu : self.nu + self.joints] = theta0
        return y
