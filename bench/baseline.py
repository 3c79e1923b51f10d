"""The numpy / scipy baselines of `npm run bench` (driven by bench/run.sh): what a scientist
would write instead of linkfish. Prints progress on stderr and one JSON document (into --out).

Cases:
  maps   stability maps with batched numpy.linalg.eigvals, stable iff
         max Re(lambda) <= 1e-9 * |A|_F:
           N = 2: the paper's two-link matrices C^-1 D (Eqn. (14), with the corrected entry
                  C[1][4] = m2 a; the same matrices as tests/analysis/two_link_oracle.rs), built for the
                  whole grid with broadcasting, solved with numpy.linalg.solve: all in the time.
           N >= 3: A(k) = A0(b) + k A1(b) broadcast over the grid, from linkfish's exported
                  reduced Jacobians A0, A1 (target/bench-results/npy/, see bench/native.rs);
                  building and loading A0, A1 is NOT in numpy's time.
         Each map's verdicts are compared cell by cell with linkfish's on the same grid.
  sim    scipy.integrate.solve_ivp (DOP853, rtol = 1e-10, atol = 1e-12) on the numpy model of
         bench/chain_model.py, after checking that model against linkfish (right-hand sides at
         fixed states, and the kinetic-energy series at a few sample times).
"""

import argparse
import json
import os
import sys
import time

import numpy as np
import scipy
import threadpoolctl
from scipy.integrate import solve_ivp

from chain_model import Chain, inertia

STABLE_TOL = 1e-9


def log(msg):
    print(f"bench python: {msg}", file=sys.stderr, flush=True)


def time_it(f, min_reps, max_reps, min_total):
    """As bench/native.rs: one untimed warm-up unless it took over a second, then at least
    min_reps runs and min_total seconds (or max_reps)."""
    samples = []
    t0 = time.perf_counter()
    result = f()
    first = time.perf_counter() - t0
    if first > 1.0:
        samples.append(first)
    while len(samples) < min_reps or (sum(samples) < min_total and len(samples) < max_reps):
        t0 = time.perf_counter()
        result = f()
        samples.append(time.perf_counter() - t0)
    return samples, result


def stats(samples):
    return {
        "median": float(np.median(samples)),
        "min": float(np.min(samples)),
        "max": float(np.max(samples)),
        "reps": len(samples),
        "samples": [float(s) for s in samples],
    }


def axis(lo, hi, n):
    return np.linspace(lo, hi, n)


def classify(a):
    """Verdict codes (0 stable, 1 unstable) of a stack of matrices by batched eigvals."""
    ev = np.linalg.eigvals(a)
    norm = np.linalg.norm(a, axis=(-2, -1))
    return (ev.real.max(axis=-1) > STABLE_TOL * norm).astype(np.uint8)


def two_link_matrices(b, k):
    """The paper's Eqn. (14), corrected: A = C^-1 D for every (k, b) of the grid, (nk, nb, 5, 5)."""
    m1, m2, j = inertia(b)
    a = u = 1.0
    beta = (m1 - m2) * u
    jj = j + m2 * a * a
    nb, nk = b.size, k.size
    c = np.zeros((nb, 5, 5))
    c[:, 0, 0] = 1.0
    c[:, 1, 1] = 2.0 * m2
    c[:, 1, 4] = m2 * a  # the entry missing from the printed equation
    c[:, 2, 2] = 2.0 * jj
    c[:, 2, 4] = jj
    c[:, 3, 1] = -m2 * a
    c[:, 3, 2] = jj
    c[:, 4, 3] = 1.0
    d = np.zeros((nk, nb, 5, 5))
    d[:, :, 1, 2] = -2.0 * m1 * u
    d[:, :, 1, 4] = -beta
    d[:, :, 2, 1] = 2.0 * beta
    d[:, :, 2, 3] = -beta * u
    d[:, :, 3, 1] = beta
    d[:, :, 3, 2] = m2 * a * u
    d[:, :, 3, 3] = k[:, None]
    d[:, :, 4, 4] = 1.0
    return np.linalg.solve(c[None], d)


def two_link_map(b, k):
    """Verdicts (nk, nb) of the two-link grid, from the paper's matrices."""
    return classify(two_link_matrices(b, k))


def affine_map(a0, a1, k, max_bytes=256 << 20):
    """A = A0 + k A1 broadcast over the grid (rows of k in chunks of at most max_bytes)."""
    nb, dim = a0.shape[0], a0.shape[1]
    rows = max(1, int(max_bytes // (nb * dim * dim * 8)))
    out = np.empty((k.size, nb), np.uint8)
    for s in range(0, k.size, rows):
        kk = k[s : s + rows]
        out[s : s + rows] = classify(a0[None] + kk[:, None, None, None] * a1[None])
    return out


CLEAR = 1e-6  # a growth rate above CLEAR * |A|_F is far beyond rounding: a clear instability
# The spectrum of A' is symmetric under lambda -> -lambda, so det A' = prod(-mu_i) over the N
# values mu = lambda^2: det A' < 0 means an odd number of real pairs +-sqrt(mu), mu > 0, i.e.
# certainly a real eigenvalue > 0, whatever the rounding of the eigenvalues (LU is backward
# stable and only the sign is used).


def cross_check(verdict, ours, matrix_at, b, k):
    """Cells where numpy's verdict differs from linkfish's, with LAPACK's max Re(lambda): the
    clear-cut ones are those where LAPACK's growth rate exceeds CLEAR * |A|_F."""
    out = {"differ": 0, "linkfish_stable_lapack_clearly_unstable": 0,
           "linkfish_stable_det_negative": 0, "examples": []}
    for ik, ib in zip(*np.nonzero((verdict == 0) != (ours == 0))):
        out["differ"] += 1
        a = matrix_at(ik, ib)
        g = float(np.linalg.eigvals(a).real.max())
        rel = g / float(np.linalg.norm(a))
        if ours[ik, ib] == 0 and np.linalg.slogdet(a)[0] < 0:
            out["linkfish_stable_det_negative"] += 1
        if ours[ik, ib] == 0 and rel > CLEAR:
            out["linkfish_stable_lapack_clearly_unstable"] += 1
            if len(out["examples"]) < 5 or rel > out["examples"][-1]["rel"]:
                out["examples"].append({"b": float(b[ib]), "k": float(k[ik]), "lapack_growth": g,
                                        "rel": rel})
                out["examples"] = sorted(out["examples"], key=lambda e: -e["rel"])[:5]
    return out


def spot_checks(args, export):
    npy = os.path.join(args.dir, "npy")
    rows = []
    for spot in export.get("spots", []):
        mats = np.load(os.path.join(npy, spot["file"]))
        for a, p in zip(mats, spot["points"]):
            g = float(np.linalg.eigvals(a).real.max())
            rel = g / float(np.linalg.norm(a))
            det_sign = float(np.linalg.slogdet(a)[0])
            rows.append({"links": spot["links"], "b": p["b"], "k": p["k"],
                         "linkfish_verdict": p["verdict"], "linkfish_growth": p["growth_rate"],
                         "lapack_growth": g, "lapack_rel": rel, "det_sign": det_sign,
                         "clear_disagreement": bool(p["verdict"] == "stable"
                                                    and (rel > CLEAR or det_sign < 0))})
            log(f"spot check N = {spot['links']}, b = {p['b']}, k = {p['k']:g}: linkfish "
                f"{p['verdict']} (growth {p['growth_rate']:.3e}), LAPACK max Re {g:.3e} "
                f"({rel:.1e} |A|_F), sign det A' = {det_sign:+.0f}")
    return rows


def case_maps(args):
    export = json.load(open(os.path.join(args.dir, "native_export.json")))
    spots = spot_checks(args, export)
    npy = os.path.join(args.dir, "npy")
    rows = []
    for e in export["export"]:
        links = e["links"]
        (blo, bhi, nb), (klo, khi, nk) = e["b"], e["k"]
        b, k = axis(blo, bhi, nb), axis(klo, khi, nk)
        if links == 2:
            f = lambda: two_link_map(b, k)
            matrix_at = lambda ik, ib: two_link_matrices(b[ib : ib + 1], k[ik : ik + 1])[0, 0]
            method = "paper C^-1 D (5x5), built, solved and classified in the timed region"
            excluded = None
        else:
            a0 = np.load(os.path.join(npy, f"A0_N{links}.npy"))
            a1 = np.load(os.path.join(npy, f"A1_N{links}.npy"))
            f = lambda: affine_map(a0, a1, k)
            matrix_at = lambda ik, ib: a0[ib] + k[ik] * a1[ib]
            method = f"A0 + k A1 ({2 * links}x{2 * links}) broadcast, eigvals, classified"
            excluded = e["a0_a1_build_s"]
        quick = args.quick
        samples, verdict = time_it(f, 1 if quick else 3, 1 if quick else 10, 0 if quick else 3.0)
        ours = np.load(os.path.join(npy, f"verdict_N{links}.npy"))
        agree = float(np.mean((verdict == 0) == (ours == 0)))
        check = cross_check(verdict, ours, matrix_at, b, k)
        med = float(np.median(samples))
        pts = nb * nk
        log(f"map N = {links} {nb} x {nk}: {med:.3f} s median, {pts / med:.3e} points/s, "
            f"{100 * agree:.2f}% of cells agree with linkfish")
        rows.append({
            "links": links, "b": e["b"], "k": e["k"], "points": pts, "method": method,
            "time": stats(samples), "points_per_s": pts / med,
            "excluded_a0_a1_build_s": excluded,
            "linkfish_same_grid_s": e["linkfish_same_grid_s"],
            "stable_cells": int(np.sum(verdict == 0)),
            "linkfish_stable_cells": int(np.sum(ours == 0)),
            "agreement": agree, "cross_check": check,
        })
        if check["linkfish_stable_lapack_clearly_unstable"]:
            log(f"  N = {links}: {check['linkfish_stable_lapack_clearly_unstable']} cells stable for "
                f"linkfish where LAPACK's growth rate exceeds {CLEAR:g} |A|_F ({check['linkfish_stable_det_negative']} of them with det A' < 0), e.g. "
                f"{check['examples'][0]}")
    return {"maps": rows, "spots": spots}


def case_sim(args):
    ref = json.load(open(os.path.join(args.dir, "sim_check.json")))
    links, b, k = ref["links"], ref["b"], ref["k"]
    chain = Chain(links, b, k)
    m = chain.nu + chain.joints
    # 1. The model against linkfish's right-hand side at fixed states.
    rhs_err = 0.0
    for c in ref["rhs_checks"]:
        f = chain.rhs_reduced(np.array(c["x"]))
        scale = max(1.0, float(np.max(np.abs(c["rhs"]))))
        rhs_err = max(rhs_err, float(np.max(np.abs(f - np.array(c["rhs"])))) / scale)
        ke = chain.kinetic_energy(np.array(c["x"]))
        rhs_err = max(rhs_err, abs(ke - c["kinetic_energy"]) / c["kinetic_energy"])
    log(f"model check: right-hand side and T at {len(ref['rhs_checks'])} states agree with "
        f"linkfish to {rhs_err:.1e} (relative)")
    t_eval = np.array(ref["t"])
    y0 = chain.initial_state(1.0, ref["theta0"])
    opts = dict(method="DOP853", rtol=1e-10, atol=1e-12, t_eval=t_eval)

    def run():
        return solve_ivp(chain.rhs, (0.0, ref["t_end"]), y0, **opts)

    sol = run()
    if sol.status != 0:
        raise SystemExit(f"solve_ivp failed: {sol.message}")
    ke = np.array([chain.kinetic_energy(sol.y[:m, i]) for i in range(t_eval.size)])
    energy = np.array([chain.energy(sol.y[:m, i]) for i in range(t_eval.size)])
    drift = float(np.max(np.abs(energy - energy[0])) / abs(energy[0]))
    # 2. The kinetic-energy series against linkfish's at a few sample times.
    ke_ref = np.array(ref["kinetic_energy"])
    picks = [0, 10, 100, 500, t_eval.size - 1]
    series = [{"t": float(t_eval[i]), "python": float(ke[i]), "linkfish": float(ke_ref[i]),
               "rel_diff": float(abs(ke[i] - ke_ref[i]) / ke_ref[i])} for i in picks]
    worst = max(s["rel_diff"] for s in series)
    ok = worst <= 1e-8 and rhs_err <= 1e-12
    for s in series:
        log(f"  T(t = {s['t']:g}): python {s['python']:.15f}, linkfish {s['linkfish']:.15f}, "
            f"relative difference {s['rel_diff']:.1e}")
    log(f"kinetic-energy check (<= 1e-8 at those times): {'passed' if ok else 'FAILED'}")
    quick = args.quick
    samples, _ = time_it(run, 1 if quick else 3, 1 if quick else 5, 0)
    med = float(np.median(samples))
    log(f"solve_ivp DOP853 to t = {ref['t_end']:g}: {med:.3f} s median, {sol.nfev} right-hand "
        f"sides, energy error {drift:.2e}")
    return {"sim": {
        "time": stats(samples), "energy_drift": drift, "nfev": int(sol.nfev),
        "steps_estimate": int(round((sol.nfev - 1) / 12)),
        "rtol": 1e-10, "atol": 1e-12, "method": "DOP853",
        "model_check_rel": rhs_err, "ke_check": series, "ke_check_worst": worst,
        "check_passed": bool(ok),
    }}


def environment():
    return {
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "threadpoolctl": threadpoolctl.__version__,
        "threadpools": threadpoolctl.threadpool_info(),
        "openblas_env": {k: os.environ.get(k) for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE",
                                                       "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")},
    }


def main():
    p = argparse.ArgumentParser()
    p.add_argument("case", choices=["maps", "sim", "env"])
    p.add_argument("--dir", default="target/bench-results")
    p.add_argument("--out")
    p.add_argument("--quick", action="store_true")
    args = p.parse_args()
    result = {"maps": case_maps, "sim": case_sim, "env": lambda a: {"env": environment()}}[
        args.case](args)
    text = json.dumps(result, indent=2)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")
    else:
        print(text)


if __name__ == "__main__":
    main()
