"""The spectrum of steady swimming in multiple precision, from a formulation independent of
linkfish's (for the investigation of the free chain, k = 0, and of small k; not part of
`npm test` or `npm run bench`).

Linkfish linearises the reduced Lagrangian in joint coordinates (src/analysis/linearize.rs).
Here the same model (N identical ellipses, decoupled added mass m1, m2, J, unit speed along the
straight chain, semi-major axis 1, touching tips) is linearised afresh by Newton-Euler with the
hinge forces, in the lateral displacements Y_0..Y_N of the hinges: link i = 1..N has centre
y_i = (Y_(i-1) + Y_i) / 2 and heading phi_i = (Y_i - Y_(i-1)) / 2; its lateral momentum
m2 y_dot - Delta phi (Delta = m2 - m1) changes by the hinge forces g_i - g_(i-1), its angular
momentum by the Munk moment -Delta (y_dot - phi), the hinge torques g_i + g_(i-1) and the
springs k (theta_i - theta_(i-1)), theta_i = phi_(i+1) - phi_i, with g_0 = g_N = 0 and
theta_0 = theta_N = 0 (free ends). Eliminating g (g_i = sum of the first i lateral equations,
the last of them the total lateral force) leaves the quadratic eigenproblem
(lam^2 K2 + lam K1 + K0) Y = 0 of size N + 1, solved as its companion matrix (2N + 2
eigenvalues: linkfish's 2N and two zeros of the rigid translation and rotation, dropped) by
mpmath's eig at `--dps` digits, with the eigenvalue condition numbers |l| |r| / |l^H r| of the
companion matrix when `--cond`. `--round` rounds the companion matrix to doubles first
(how far rounding the data alone moves the eigenvalues), `--closed-form` prints the distance
of each eigenvalue to the nearest root of linkfish's closed form at k = 0 (docs/model.md,
section 4a), evaluated here in the same precision.

    python3 -m venv target/hp-venv && target/hp-venv/bin/pip install -r bench/requirements-hp.txt
    target/hp-venv/bin/python bench/free_chain_hp.py --links 16 --b 0.15 --k 0 --dps 60 --cond

Precision: the eigenvalues of the free chain have condition numbers up to ~1e18 at N = 16,
~1e37 at N = 32 and ~1e72 at N = 64 (b = 0.15), so `--dps` must exceed their log10 by the
digits wanted; run twice at different `--dps` to see the digits that are settled.
"""

import argparse
import time

import mpmath as mp


def inertia(b):
    b2 = b * b
    return b + b2, b + 1, b * (1 + b2) / 4 + (1 - b2) ** 2 / 8


def companion(links, b, k, round_to_double=False):
    n = links + 1
    b, k = mp.mpf(b), mp.mpf(k)
    m1, m2, jj = inertia(b)
    delta = m2 - m1
    half = mp.mpf(1) / 2
    zero = [mp.mpf(0)] * n

    def form(*terms):
        out = [mp.mpf(0)] * n
        for c, v in terms:
            for t in range(n):
                out[t] += c * v[t]
        return out

    def centre(i):
        v = list(zero)
        v[i - 1] += half
        v[i] += half
        return v

    def heading(i):
        v = list(zero)
        v[i - 1] -= half
        v[i] += half
        return v

    def joint(i):
        if i <= 0 or i >= links:
            return list(zero)
        return form((1, heading(i + 1)), (-1, heading(i)))

    # (lam^2, lam, 1) coefficients of link i's lateral force and torque balances.
    force = [(form((m2, centre(i))), form((-delta, heading(i))), list(zero)) for i in range(1, n)]
    torque = [
        (
            form((jj, heading(i))),
            form((delta, centre(i))),
            form((-delta, heading(i)), (-k, joint(i)), (k, joint(i - 1))),
        )
        for i in range(1, n)
    ]
    g = [(list(zero),) * 3]
    for i in range(links):
        g.append(tuple(form((1, g[-1][p]), (1, force[i][p])) for p in range(3)))
    rows = [
        tuple(form((1, torque[i - 1][p]), (-1, g[i][p]), (-1, g[i - 1][p])) for p in range(3))
        for i in range(1, n)
    ]
    rows.append(g[links])
    k2, k1, k0 = (mp.matrix([r[p] for r in rows]) for p in range(3))
    inv = mp.inverse(k2)
    a0, a1 = -inv * k0, -inv * k1
    a = mp.zeros(2 * n, 2 * n)
    for r in range(n):
        a[r, n + r] = 1
        for c in range(n):
            a[n + r, c] = a0[r, c]
            a[n + r, n + c] = a1[r, c]
    if round_to_double:
        for r in range(2 * n):
            for c in range(2 * n):
                a[r, c] = mp.mpf(float(a[r, c]))
    return a


def closed_form(links, b):
    """The 2N eigenvalues of linkfish's closed form at k = 0 (touching tips), in mpmath."""
    m1, m2, jj = inertia(mp.mpf(b))
    delta = m2 - m1
    mu = [delta * m1 / (m2 * jj)]
    for j in range(1, links):
        if 2 * j > links:
            break
        if 2 * j == links:
            mu.append(delta / (m2 + jj))
            break
        c2 = mp.cos(mp.pi * j / links) ** 2
        # ((m2 + J) mu - Delta)^2 - c2 (((m2 - J) mu + Delta)^2 - 4 Delta^2 mu) = 0
        qa = (m2 + jj) ** 2 - c2 * (m2 - jj) ** 2
        qb = -2 * delta * (m2 + jj) - c2 * (2 * delta * (m2 - jj) - 4 * delta**2)
        qc = delta**2 * (1 - c2)
        r = mp.sqrt(mp.mpc(qb * qb - 4 * qa * qc))
        mu += [(-qb + r) / (2 * qa), (-qb - r) / (2 * qa)]
    out = []
    for m in mu:
        s = mp.sqrt(mp.mpc(m))
        out += [s, -s]
    return out


def spectrum(links, b, k, dps, cond=False, round_to_double=False):
    with mp.workdps(dps):
        a = companion(links, b, k, round_to_double)
        if cond:
            ev, left, right = mp.eig(a, left=True, right=True)
        else:
            ev = mp.eig(a, left=False, right=False)
        ev = list(ev)
        rigid = set(sorted(range(len(ev)), key=lambda i: abs(ev[i]))[:2])
        out = []
        for i, z in enumerate(ev):
            if i in rigid:
                continue
            kappa = None
            if cond:
                lv, rv = left[i, :], right[:, i]
                kappa = mp.norm(lv) * mp.norm(rv) / abs((lv * rv)[0])
            out.append((z, kappa))
        out.sort(key=lambda t: (-mp.re(t[0]), -mp.im(t[0])))
        return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--links", type=int, required=True)
    p.add_argument("--b", default="0.15")
    p.add_argument("--k", default="0")
    p.add_argument("--dps", type=int, default=60)
    p.add_argument("--cond", action="store_true")
    p.add_argument("--round", action="store_true")
    p.add_argument("--closed-form", action="store_true")
    p.add_argument("--all", action="store_true", help="every eigenvalue, not only Re >= 0")
    args = p.parse_args()
    start = time.time()
    out = spectrum(args.links, args.b, args.k, args.dps, args.cond, args.round)
    print(f"# N = {args.links}, b = {args.b}, k = {args.k}, {args.dps} digits, "
          f"{time.time() - start:.1f} s; re im [condition] [distance to the closed form]")
    with mp.workdps(args.dps):
        exact = closed_form(args.links, args.b) if args.closed_form else None
        for z, kappa in out:
            if not args.all and mp.re(z) < 0:
                continue
            line = f"{mp.nstr(mp.re(z), 20)} {mp.nstr(mp.im(z), 20)}"
            if kappa is not None:
                line += f" {mp.nstr(kappa, 3)}"
            if exact is not None:
                line += f" {mp.nstr(min(abs(z - w) for w in exact), 3)}"
            print(line)


if __name__ == "__main__":
    main()
