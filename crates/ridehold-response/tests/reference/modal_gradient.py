# Run: python3 -m venv v && v/bin/pip install numpy scipy && v/bin/python modal_gradient.py
# (docs/theory.md 12.5; not part of `cargo test`: it checks a derivation, not the engine).
# Numerical check of the ISO fast path's modal formula and of its exact derivative (a plan for
# the composed engine's fast gradient). Plant x' = A x + b_j w(t) + b_k w(t - tau), filter
# xf' = Af xf + bf a^T x, y = cf^T xf.
import numpy as np
from scipy.linalg import expm, solve_continuous_lyapunov as lyap, expm_frechet
rng = np.random.default_rng(7)
n = 3; w = 2 * n
def plant(theta):
    K = np.array([[3.0, -1.0, 0.0], [-1.0, 4.0, -1.5], [0.0, -1.5, 2.5]]) + theta * np.diag([1.0, 0.0, 0.5])
    C = np.array([[0.8, -0.2, 0.0], [-0.2, 0.9, -0.3], [0.0, -0.3, 0.7]]) * (1 + 0.3 * theta)
    Minv = np.diag([1.0, 0.5, 2.0])
    F, H = Minv @ K, Minv @ C
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-F, -H]])
    Kinv = np.linalg.inv(K)
    Fr = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    S = Kinv @ Fr
    B = np.vstack([-S, np.zeros((n, 2))])
    c = np.array([1.0, 0.3, -0.2])
    a = -np.concatenate([F.T @ c, H.T @ c])   # the acceleration row
    return A, B, a
Af = np.array([[-3.0, -40.0], [1.0, -2.0]]); bf = np.array([1.0, 0.5]); cf = np.array([0.7, 2.0])
tau = 0.37
def dense_sigma2(theta):
    A, B, a = plant(theta)
    nz = w + 2
    Az = np.zeros((nz, nz)); Az[:w, :w] = A; Az[w:, :w] = np.outer(bf, a); Az[w:, w:] = Af
    Bz = np.vstack([B, np.zeros((2, 2))])
    bj, bk = Bz[:, 0], Bz[:, 1]
    phi = expm(Az * tau) @ bj
    Q = np.outer(bj, bj) + np.outer(bk, bk) + np.outer(phi, bk) + np.outer(bk, phi)
    P = lyap(Az, -Q)
    cz = np.concatenate([np.zeros(w), cf])
    return cz @ P @ cz
mu, V = np.linalg.eig(Af); Vi = np.linalg.inv(V)
beta = Vi @ bf; gamma = V.T @ cf
omega = np.array([sum(gamma[r] * np.conj(gamma[s]) * np.conj(beta[s]) / (mu[r] + np.conj(mu[s])) for s in range(2)) for r in range(2)])
kappa = omega * beta
def modal(theta, want_grad=False, dtheta=None):
    A, B, a = plant(theta)
    bj, bk = B[:, 0], B[:, 1]
    Phi = expm(A * tau); phi = Phi @ bj
    Q = np.outer(bj, bj) + np.outer(bk, bk) + np.outer(phi, bk) + np.outer(bk, phi)
    P = lyap(A, -Q)
    total = 0.0
    parts = []
    for r in range(2):
        v = np.linalg.solve(A.T + mu[r] * np.eye(w), a)
        u = np.linalg.solve(A.T - mu[r] * np.eye(w), a)
        e = np.exp(mu[r] * tau)
        psi = phi - e * bj
        s_r = -(beta[r] * (P @ a) + beta[r] * (u @ psi) * bk) @ v
        total += -2 * (omega[r] * s_r).real
        parts.append((v, u, e, psi))
    if not want_grad:
        return total
    # exact derivative along theta: the pieces' derivatives by central differences of the
    # plant's matrices only (dA, dB, da are what the engine's slopes give exactly), then the
    # chain of the plan
    h = 1e-6
    Ap, Bp, ap = plant(theta + h); Am, Bm, am = plant(theta - h)
    dA, dB, da = (Ap - Am) / (2 * h), (Bp - Bm) / (2 * h), (ap - am) / (2 * h)
    dbj, dbk = dB[:, 0], dB[:, 1]
    dPhi = expm_frechet(A * tau, dA * tau, compute_expm=False)
    dphi = dPhi @ bj + Phi @ dbj
    dQ = (np.outer(dbj, bj) + np.outer(bj, dbj) + np.outer(dbk, bk) + np.outer(bk, dbk)
          + np.outer(dphi, bk) + np.outer(phi, dbk) + np.outer(dbk, phi) + np.outer(bk, dphi))
    dP = lyap(A, -(dA @ P + P @ dA.T + dQ))
    # the plan's coefficient form: everything as contractions, no dv or du formed
    W = np.zeros((w, w)); CA = np.zeros((w, w)); wa = np.zeros(w); wbj = np.zeros(w); wbk = np.zeros(w)
    Eright = np.zeros(w)
    for r in range(2):
        v, u, e, psi = parts[r]
        k = kappa[r]
        W += 2 * (k * np.outer(v, a)).real                    # a^T dP v
        g = k * (P @ a + (u @ psi) * bk)                      # on dv
        yt = np.linalg.solve(A + mu[r] * np.eye(w), g)
        hh = k * (bk @ v) * psi                               # on du
        zt = np.linalg.solve(A - mu[r] * np.eye(w), hh)
        wa += 2 * (k * (P @ v) + yt + zt).real                # da
        CA += -2 * (np.outer(v, yt) + np.outer(u, zt)).real   # dA (C_A[i, j] dA[i, j])
        wbk += 2 * (k * (u @ psi) * v).real                   # db_k
        wbj += 2 * (k * (bk @ v) * (Phi.T @ u - e * u)).real  # db_j
        Eright += 2 * (k * (bk @ v) * u).real                 # Frechet: tr(E dPhi), E = b_j r^T
    Wsym = 0.5 * (W + W.T)
    d_formula = (np.sum(Wsym * dP) + np.sum(CA * dA) + wa @ da + wbk @ dbk + wbj @ dbj
                 + Eright @ dPhi @ bj)
    return total, d_formula
d0 = dense_sigma2(0.4)
m0, g = modal(0.4, True)
h = 1e-5
fd = (dense_sigma2(0.4 + h) - dense_sigma2(0.4 - h)) / (2 * h)
print(f"sigma^2 dense {d0:.15e} modal {m0:.15e} rel {abs(d0 - m0) / abs(d0):.2e}")
print(f"d sigma^2/d theta: plan {g:.12e} central difference {fd:.12e} rel {abs(g - fd) / abs(fd):.2e}")
# the Frechet term by its adjoint: tr(E L(A tau, tau dA)) = tr(G dA) with G from the transpose
A, B, a = plant(0.4)
E = np.outer(B[:, 0], rng.standard_normal(w))
dA = rng.standard_normal((w, w))
L = expm_frechet(A * tau, dA * tau, compute_expm=False)
lhs = np.trace(E @ L)
rhs = np.sum(expm_frechet((A * tau).T, E.T, compute_expm=False) * dA) * tau
print(f"adjoint Frechet: tr(E L) {lhs:.12e}  <G, dA> {rhs:.12e} rel {abs(lhs - rhs) / abs(lhs):.2e}")
