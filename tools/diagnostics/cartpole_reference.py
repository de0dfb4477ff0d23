#!/usr/bin/python3
"""Reference points for the cart-pole penalty, computed on the analytic equations of
motion (CLSquare's cart-pole, which plants/cartpole matches to ~1e-9 rad) instead of
Bullet, vectorised with numpy so that a search takes minutes:

  hand   an energy-pumping swing-up with cart centring and an LQR catch near the top,
         its five gains tuned by a seeded random search on the 100 training states:
         what penalty the plant allows at all;
  pso    the FPSRL policy class (our bounds, 4 mirrored or N plain rules) searched by
         the same constricted ring PSO as trainer/pso, but with the true dynamics as
         fitness: whether the world model or the search limits FPSRL.
  clone  the hand controller's actions on the states it visits, fitted into the FPSRL
         class by CMA-ES on the squared action error (behaviour cloning), then scored:
         whether the class can express the controller that reaches the paper's level.

The start states are drawn like the paper's ([-pi, pi] x 0 x [-0.5, 0.5] x 0) from
numpy's generator (seed 1 train, seed 2 test), not the C++ sets, so the figures are
comparable in level, not state for state. Penalty: sum over 500 steps of 0.994^t for
every step outside |theta| < 0.5, |rho| < 0.5, averaged over the states.

  /usr/bin/python3 tools/diagnostics/cartpole_reference.py hand --trials 200
  /usr/bin/python3 tools/diagnostics/cartpole_reference.py pso --rules 4 --mirror --particles 50 --iterations 200
  /usr/bin/python3 tools/diagnostics/cartpole_reference.py clone --rules 4 --mirror --restarts 2
"""
import argparse
import time

import numpy as np

G, MC, MP, L, DT = 9.81, 1.0, 0.1, 0.5, 0.02
MG = MC + MP
J = 4.0 / 3.0 * MP * L * L  # rod about its pivot
LO = np.array([-np.pi, -16.2, -11.0, -9.3])  # the paper data set's observed ranges
HI = -LO


def deriv(th, thd, rho, rhod, u):
    s, c = np.sin(th), np.cos(th)
    h1 = u + MP * L * thd * thd * s
    thdd = (MG * G * s - c * h1) / (4.0 / 3.0 * MG * L - MP * L * c * c)
    return thd, thdd, rhod, (h1 - MP * L * thdd * c) / MG


def step(x, u, substeps=4):
    dt = DT / substeps
    for _ in range(substeps):
        k1 = deriv(*x, u)
        k2 = deriv(*[a + dt / 2 * b for a, b in zip(x, k1)], u)
        k3 = deriv(*[a + dt / 2 * b for a, b in zip(x, k2)], u)
        k4 = deriv(*[a + dt * b for a, b in zip(x, k3)], u)
        x = [a + dt / 6 * (p + 2 * q + 2 * r + w) for a, p, q, r, w in zip(x, k1, k2, k3, k4)]
    x[0] = (x[0] + np.pi) % (2 * np.pi) - np.pi
    return x


def start_states(n, seed):
    r = np.random.default_rng(seed)
    return [r.uniform(-np.pi, np.pi, n), np.zeros(n), r.uniform(-0.5, 0.5, n), np.zeros(n)]


def penalty(controller, states, horizon=500, gamma=0.994):
    """controller(x) -> force for every state in x (arrays of any common shape)."""
    x = [s.copy() for s in states]
    pen = np.zeros_like(x[0])
    g = 1.0
    for _ in range(horizon):
        x = step(x, np.clip(controller(x), -30.0, 30.0))
        pen += g * ~((np.abs(x[0]) < 0.5) & (np.abs(x[2]) < 0.5))
        g *= gamma
    return pen.mean(axis=-1)


# ---- hand: energy pumping + LQR ----
def lqr_gain(q_rho):
    e = 1e-6
    def nxt(v, u):
        return np.array([a[0] for a in step([np.array([c]) for c in v], np.array([u]))])
    a = np.zeros((4, 4))
    for i in range(4):
        d = np.zeros(4)
        d[i] = e
        a[:, i] = (nxt(d, 0.0) - nxt(-d, 0.0)) / (2 * e)
    b = ((nxt(np.zeros(4), e) - nxt(np.zeros(4), -e)) / (2 * e))[:, None]
    q, r, p = np.diag([10.0, 1.0, q_rho, 1.0]), np.array([[1e-3]]), np.diag([10.0, 1.0, q_rho, 1.0])
    for _ in range(5000):
        k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
        p = q + a.T @ p @ (a - b @ k)
    return k[0]


def hand_controller(gains):
    k_energy, k_rho, k_rhod, q_rho, catch = gains
    k = lqr_gain(q_rho)
    def control(x):
        th, thd, rho, rhod = x
        energy = 0.5 * J * thd ** 2 + MP * G * L * (np.cos(th) - 1.0)  # 0 upright at rest
        pump = 30.0 * k_energy * energy * thd * np.cos(th) - k_rho * rho - k_rhod * rhod
        catch_u = -(k[0] * th + k[1] * thd + k[2] * rho + k[3] * rhod)
        return np.where(np.abs(th) < catch, catch_u, pump)
    return control


def run_hand(args):
    train, test = start_states(100, 1), start_states(100, 2)
    rng = np.random.default_rng(args.seed)
    best, best_gains = np.inf, None
    for trial in range(args.trials):
        if best_gains is None or rng.random() < 0.4:
            gains = np.array([10 ** rng.uniform(-1, 2.5), 10 ** rng.uniform(-1, 1.5), 10 ** rng.uniform(-1, 1.5),
                              10 ** rng.uniform(-1, 2), rng.uniform(0.3, 1.2)])
        else:
            gains = best_gains * np.exp(rng.normal(0.0, 0.3, 5))
        gains[4] = min(gains[4], 1.5)
        f = penalty(hand_controller(gains), train)
        if f < best:
            best, best_gains = f, gains
            print(f"trial {trial}: training penalty {f:.2f}, gains {np.round(gains, 3).tolist()}", flush=True)
    print(f"best training penalty {best:.2f}, test penalty {penalty(hand_controller(best_gains), test):.2f}")


# ---- pso: the FPSRL class on the true dynamics ----
def bounds(base_rules):
    lo, hi = [], []
    for _ in range(base_rules):
        for d in range(4):
            w = HI[d] - LO[d]
            lo += [LO[d], 0.02 * w]
            hi += [HI[d], 1.0 * w]
        lo.append(-1.0)
        hi.append(1.0)
    return np.array(lo + [0.1]), np.array(hi + [10.0])


def fuzzy_controller(X, base_rules, mirror):
    """X: (P, D) parameter vectors -> a controller over states of shape (P, N)."""
    p = X.shape[0]
    blk = X[:, :-1].reshape(p, base_rules, 9)
    c, s, o, alpha = blk[:, :, 0:8:2], blk[:, :, 1:8:2], blk[:, :, 8], X[:, -1]
    if mirror:  # rule k + N/2 = rule k with centres and output negated
        c, s, o = np.concatenate([c, -c], 1), np.concatenate([s, s], 1), np.concatenate([o, -o], 1)
    def control(x):
        st = np.stack(x, -1)  # P, N, 4
        d = (st[:, :, None, :] - c[:, None, :, :]) / s[:, None, :, :]
        e = -0.5 * (d * d).sum(-1)
        m = np.exp(e - e.max(-1, keepdims=True))
        return 30.0 * np.tanh(alpha[:, None] * (m * o[:, None, :]).sum(-1) / m.sum(-1))
    return control


def run_pso(args):
    base = args.rules // 2 if args.mirror else args.rules
    train, test = start_states(100, 1), start_states(100, 2)
    lo, hi = bounds(base)
    rng = np.random.default_rng(args.seed)
    n, d = args.particles, len(lo)
    def fitness(X):
        return penalty(fuzzy_controller(X, base, args.mirror), [np.repeat(s[None, :], len(X), 0) for s in train])
    x = rng.uniform(lo, hi, (n, d))
    v = rng.uniform(-(hi - lo), hi - lo, (n, d)) * 0.25
    vmax = 0.5 * (hi - lo)
    f = fitness(x)
    pbest, pf = x.copy(), f.copy()
    t0 = time.time()
    ring = np.stack([np.roll(np.arange(n), 1), np.arange(n), np.roll(np.arange(n), -1)])
    for it in range(1, args.iterations):
        nb = ring[pf[ring].argmin(0), np.arange(n)]
        v = 0.7298 * v + 1.49618 * rng.random((n, d)) * (pbest - x) + 1.49618 * rng.random((n, d)) * (pbest[nb] - x)
        v = np.clip(v, -vmax, vmax)
        x = x + v
        out = (x < lo) | (x > hi)
        x, v[out] = np.clip(x, lo, hi), 0.0  # absorbing walls, as trainer/pso
        f = fitness(x)
        better = f < pf
        pbest[better], pf[better] = x[better], f[better]
        if it % 10 == 0:
            print(f"iteration {it}, {(it + 1) * n} evaluations, best {pf.min():.2f}, {time.time() - t0:.0f} s", flush=True)
    b = pbest[pf.argmin()][None, :]
    test_pen = penalty(fuzzy_controller(b, base, args.mirror), [s[None, :] for s in test])[0]
    print(f"best training penalty {pf.min():.2f} after {args.iterations * n} evaluations, test penalty {test_pen:.2f}")


# ---- clone: the hand controller fitted into the FPSRL class ----
# The gains `hand --trials 200 --seed 0` finds (training penalty 43.16, test 41.02).
HAND_GAINS = [9.594, 19.36, 18.88, 0.925, 0.662]


def cmaes(f, z0, sigma, lam, generations, seed):
    """Minimises f over the unit box (samples clipped into it); f maps (lam, n) -> (lam,).
    Plain (mu/mu_w, lam) CMA-ES with rank-one and rank-mu updates; returns (z, f(z))."""
    rng = np.random.default_rng(seed)
    n, mu = len(z0), lam // 2
    w = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
    w /= w.sum()
    mueff = 1.0 / (w ** 2).sum()
    cc = (4 + mueff / n) / (n + 4 + 2 * mueff / n)
    cs = (mueff + 2) / (n + mueff + 5)
    c1 = 2 / ((n + 1.3) ** 2 + mueff)
    cmu = min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) ** 2 + mueff))
    damps = 1 + 2 * max(0.0, np.sqrt((mueff - 1) / (n + 1)) - 1) + cs
    chi_n = np.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))
    m, cov, ps, pc = np.array(z0, float), np.eye(n), np.zeros(n), np.zeros(n)
    best, best_z = np.inf, m.copy()
    for g in range(generations):
        d2, b = np.linalg.eigh(cov)
        d = np.sqrt(np.maximum(d2, 1e-20))
        z = np.clip(m + sigma * (rng.standard_normal((lam, n)) * d @ b.T), 0.0, 1.0)
        fz = f(z)
        order = np.argsort(fz)
        if fz[order[0]] < best:
            best, best_z = fz[order[0]], z[order[0]].copy()
        y = (z[order[:mu]] - m) / sigma
        y_mean = w @ y
        m = m + sigma * y_mean
        ps = (1 - cs) * ps + np.sqrt(cs * (2 - cs) * mueff) * (b @ np.diag(1 / d) @ b.T) @ y_mean
        h_sigma = np.linalg.norm(ps) / np.sqrt(1 - (1 - cs) ** (2 * (g + 1))) < (1.4 + 2 / (n + 1)) * chi_n
        pc = (1 - cc) * pc + h_sigma * np.sqrt(cc * (2 - cc) * mueff) * y_mean
        cov = (1 - c1 - cmu) * cov + c1 * np.outer(pc, pc) + cmu * (y.T * w) @ y
        sigma *= np.exp(cs / damps * (np.linalg.norm(ps) / chi_n - 1))
    return best_z, best


def run_clone(args):
    base = args.rules // 2 if args.mirror else args.rules
    train, test = start_states(100, 1), start_states(100, 2)
    hand = hand_controller(np.array(HAND_GAINS))
    print(f"hand controller: training penalty {penalty(hand, train):.2f}, test {penalty(hand, test):.2f}")
    visited, actions = [], []
    x = [s.copy() for s in train]
    for _ in range(args.steps):  # the states the hand controller visits, and its forces there
        u = np.clip(hand(x), -30.0, 30.0)
        visited.append(np.stack(x, -1))
        actions.append(u / 30.0)
        x = step(x, u)
    states, target = np.concatenate(visited), np.concatenate(actions)
    columns = [states[:, k][None, :] for k in range(4)]
    lo, hi = bounds(base)

    def action_error(z):
        forces = fuzzy_controller(lo + z * (hi - lo), base, args.mirror)([np.repeat(c, len(z), 0) for c in columns])
        return ((forces / 30.0 - target[None, :]) ** 2).mean(-1)

    def class_penalty(z, states_):
        X = (lo + z * (hi - lo))[None, :]
        return penalty(fuzzy_controller(X, base, args.mirror), [s[None, :] for s in states_])[0]

    rng = np.random.default_rng(args.seed)
    t0 = time.time()
    for restart in range(args.restarts):
        z, err = cmaes(action_error, rng.uniform(0.2, 0.8, len(lo)), 0.3, 24, args.generations,
                       args.seed * 100 + restart)
        print(f"restart {restart}: {len(states)} states, RMS action error {np.sqrt(err):.3f} of the force range, "
              f"penalty training {class_penalty(z, train):.2f}, test {class_penalty(z, test):.2f}, "
              f"{time.time() - t0:.0f} s", flush=True)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    h = sub.add_parser("hand", help="energy pumping + LQR, gains by random search")
    h.add_argument("--trials", type=int, default=200)
    h.add_argument("--seed", type=int, default=0)
    s = sub.add_parser("pso", help="the FPSRL policy class searched on the true dynamics")
    s.add_argument("--rules", type=int, default=4)
    s.add_argument("--mirror", action="store_true")
    s.add_argument("--particles", type=int, default=50)
    s.add_argument("--iterations", type=int, default=200)
    s.add_argument("--seed", type=int, default=7)
    c = sub.add_parser("clone", help="the hand controller fitted into the FPSRL class, then scored")
    c.add_argument("--rules", type=int, default=4)
    c.add_argument("--mirror", action="store_true")
    c.add_argument("--steps", type=int, default=300, help="steps of the hand controller's rollouts to fit")
    c.add_argument("--restarts", type=int, default=2)
    c.add_argument("--generations", type=int, default=400, help="CMA-ES generations (population 24) per restart")
    c.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    {"hand": run_hand, "pso": run_pso, "clone": run_clone}[args.what](args)


if __name__ == "__main__":
    main()
