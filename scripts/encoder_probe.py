#!/usr/bin/env python3
"""Batch probe of candidate encoders for issue 39: can a feature tell a held cup from a lying one?

Collects camera frames with ground-truth labels from skillab's Bullet world (cached as uint8 .npz),
then, for every candidate encoder (fitted in batch, numpy only), reports:

  auc_lda    supervised upper bound: a Fisher LDA readout on the candidate's feature space, fitted on
             the held / lying frames of the train seed's scripted near-cup stream, AUC of held (positive)
             against lying on the test seed's scripted near-cup frames;
  auc_lda_ex the same readout's AUC on the test seed's explore_cup-option frames (held vs lying);
  auc_sfa    unsupervised: batch SFA on the candidate's feature space of the train seed's explore_cup
             stream; the best of its slowest `--sfa-out` features (chosen by AUC on the train seed's
             scripted frames, sign-free), its AUC on the test seed's scripted near-cup frames;
  topple     the candidate's slowest feature, fitted by batch SFA on the train seed's random walk in
             topple.yaml's world, agreement with cup_toppled on the test seed's random walk (threshold
             chosen on the train seed, sign included);
  us/frame   wall time of the fitted candidate's forward pass (the near-cup transform), per frame, one
             thread.

Streams (all in configs/experiment/grasp.yaml's world except `walk`):
  scripted   a near-cup grasp policy: approach the cup's cell with the hand open, close (a grasp when
             the cup stands there), carry it 2-12 moves inside the 3 x 3 cells around home, bring it back,
             open; or close beside the cup and push it over; else a random in-region action.
  explore    the explore_cup option's own rule (core/src/pipeline/world.cpp option_action): uniform
             actions inside the 3 x 3 cells around home, hand_rule carry.
  walk       the random walk (six actions uniformly) in configs/experiment/topple.yaml's world.

Every random draw comes from numpy's PCG64 seeded by the world seed and the stream's name, and the
world from the same seed, so one command gives the same numbers. Use development seeds 0-9 only.

Columns also printed: auc_lda_train (the readout on its own training frames: the gap to auc_lda is
what does not carry over to another seed), auc_sfa_first (the slowest feature alone), topple_train
(agreement on the train seed's walk). Batch candidates (numpy): linear_pcaK (full-frame PCA whitening to
K dims), quad_pcaK (its quadratic expansion, SFA-2), patch* (patch-wise hierarchies), crop_* (the PCA
spent on a window around the cup's home), *_k3 (the topple feature picked among 3 by lowest
kurtosis). Online candidates (the real plugins through the Python module): online_incsfa (today's
default encoder), online_incsfaK, online_ccipca_quadratic_sfa (configs/encoder/ccipca_quadratic_sfa.yaml),
online_ccipca15_quadratic_sfa, online_incsfa_quadratic_incsfa, online_ccipca_quadratic_incsfa.

Example (frames cached under --cache: 6 x 20,000 frames, about 2.5 minutes; every candidate about
30 minutes on one core, a single one 1-4 minutes):
  OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 PYTHONPATH=build/python \\
    /usr/bin/python3 scripts/encoder_probe.py --train-seed 0 --test-seed 1 --frames 20000
"""

import argparse
import hashlib
import json
import os
import sys
import time

import numpy as np

STREAMS_VERSION = "v1"  # in the cache's file names: change it when a policy or a stream changes
HOME = (2, 2)
NORTH, EAST, SOUTH, WEST, CLOSE, OPEN = range(6)
MOVES = {NORTH: (0, 1), EAST: (1, 0), SOUTH: (0, -1), WEST: (-1, 0)}
LABELS = ("cup_toppled", "cup_grasped", "hand_closed", "cup_displaced", "cup_occluded",
          "interactor_active")
COLS, ROWS = 10, 5


def in_region(c):
    return max(abs(c[0] - HOME[0]), abs(c[1] - HOME[1])) <= 1


def neighbour(c, a):
    if a not in MOVES:
        return c
    d = MOVES[a]
    t = (c[0] + d[0], c[1] + d[1])
    if not (0 <= t[0] < COLS and 0 <= t[1] < ROWS):
        return c
    return t


def path(frm, to):
    p = []
    p += [EAST] * max(0, to[0] - frm[0]) + [WEST] * max(0, frm[0] - to[0])
    p += [NORTH] * max(0, to[1] - frm[1]) + [SOUTH] * max(0, frm[1] - to[1])
    return p


def explore_action(cell, hand, rng):
    """explore_cup's rule (option_action with radius 1 and hand_rule carry, uniform weights)."""
    closed = bool(hand["closed"])
    confined = in_region(cell)
    carry = confined and closed
    held_from_center = carry and tuple(hand["closed_at"]) == HOME
    allowed = []
    for a in range(6):
        to = neighbour(cell, a)
        if confined and not in_region(to):
            continue
        move = a < CLOSE
        if carry and not held_from_center and move:
            continue
        if held_from_center and a == OPEN and cell != HOME:
            continue
        allowed.append(a)
    return allowed[rng.integers(len(allowed))]


class ScriptedGrasp:
    """Near-cup grasp policy (see the module docstring). Keeps a plan of actions."""

    def __init__(self, rng):
        self.rng = rng
        self.plan = []

    def region_walk(self, cell, k):
        acts = []
        for _ in range(k):
            opts = [a for a in MOVES if in_region(neighbour(cell, a)) and neighbour(cell, a) != cell]
            opts.append(CLOSE)  # a "stay" while closed
            a = opts[self.rng.integers(len(opts))]
            acts.append(a)
            cell = neighbour(cell, a)
        return acts, cell

    def __call__(self, cell, hand, labels):
        rng = self.rng
        if self.plan:
            return self.plan.pop(0)
        closed = bool(hand["closed"])
        if labels["cup_grasped"]:
            walk, end = self.region_walk(cell, int(rng.integers(2, 13)))
            self.plan = walk + path(end, HOME) + [OPEN]
            return self.plan.pop(0)
        r = rng.random()
        if labels["cup_toppled"] or r > 0.6:
            opts = [a for a in range(6) if in_region(neighbour(cell, a))]
            return opts[rng.integers(len(opts))]
        nb = [(HOME[0] + d[0], HOME[1] + d[1]) for d in MOVES.values()]
        side = nb[rng.integers(4)]
        plan = ([OPEN] if closed else []) + path(cell, side)
        if r < 0.5:  # grasp: open hand over the cup, close
            plan += path(side, HOME) + [CLOSE]
        else:  # topple: close beside the cup, push into its cell
            plan += [CLOSE] + path(side, HOME)
        self.plan = plan
        return self.plan.pop(0)


def stream_rng(seed, name):
    h = int(hashlib.sha256(f"{name}:{seed}".encode()).hexdigest()[:16], 16)
    return np.random.Generator(np.random.PCG64(h))


def collect(root, stream, seed, frames):
    import skillab

    config = "configs/experiment/topple.yaml" if stream == "walk" else "configs/experiment/grasp.yaml"
    w = skillab.World(os.path.join(root, config), [], seed=seed)
    rng = stream_rng(seed, stream)
    start = HOME if stream != "walk" else None
    obs = w.reset(seed=seed, cell=start) if start else w.reset(seed=seed)
    info = w.info
    X = np.empty((frames,) + obs.shape, np.uint8)
    L = {k: np.empty(frames, np.uint8) for k in LABELS}
    policy = ScriptedGrasp(rng) if stream == "scripted" else None
    for t in range(frames):
        cell = tuple(info["cell"])
        if stream == "walk":
            a = int(rng.integers(6))
        elif stream == "explore":
            a = explore_action(cell, info["hand"], rng)
        else:
            a = policy(cell, info["hand"], info["labels"])
        obs, info = w.step(int(a))
        X[t] = np.rint(obs * 255.0).astype(np.uint8)
        for k in LABELS:
            L[k][t] = bool(info["labels"][k])
    return X, L


def load(root, cache, stream, seed, frames):
    os.makedirs(cache, exist_ok=True)
    f = os.path.join(cache, f"{stream}_s{seed}_n{frames}_{STREAMS_VERSION}.npz")
    if not os.path.exists(f):
        t0 = time.time()
        X, L = collect(root, stream, seed, frames)
        np.savez(f + ".tmp.npz", X=X, **L)
        os.replace(f + ".tmp.npz", f)
        print(f"# collected {f} in {time.time() - t0:.0f} s", file=sys.stderr)
    d = np.load(f)
    return d["X"], {k: d[k].astype(bool) for k in LABELS}


# ---------------------------------------------------------------- building blocks (numpy, batch)

def as_float(X, sl=None):
    """uint8 frames (T, cams, H, W) -> float32 rows; sl: a (row slice, col slice) patch."""
    if sl is not None:
        X = X[:, :, sl[0], sl[1]]
    return X.reshape(len(X), -1).astype(np.float32) / 255.0


def top_eig(X, k, rng, iters=3):
    """Top-k principal directions of centred rows X by randomized subspace iteration."""
    d = X.shape[1]
    if d <= 1500:
        C = (X.T @ X).astype(np.float64) / len(X)
        lam, V = np.linalg.eigh(C)
        o = np.argsort(lam)[::-1][:k]
        return lam[o], V[:, o].astype(np.float32)
    Q = rng.standard_normal((d, k + 10)).astype(np.float32)
    for _ in range(iters):
        Q, _ = np.linalg.qr(X.T @ (X @ Q))
    B = X @ Q
    C = (B.T @ B).astype(np.float64) / len(X)
    lam, U = np.linalg.eigh(C)
    o = np.argsort(lam)[::-1][:k]
    return lam[o], (Q @ U[:, o].astype(np.float32))


class Whiten:
    def __init__(self, k, floor=1e-6):
        self.k, self.floor = k, floor

    def fit(self, X, rng):
        self.mean = X.mean(0)
        lam, V = top_eig(X - self.mean, self.k, rng)
        keep = lam > self.floor * lam[0]
        self.W = (V[:, keep] / np.sqrt(lam[keep])).astype(np.float32)
        return self

    def __call__(self, X):
        return (X - self.mean) @ self.W


def quad(Z):
    """[z, z_i z_j for i <= j]."""
    n, d = Z.shape
    iu = np.triu_indices(d)
    return np.hstack([Z, (Z[:, :, None] * Z[:, None, :])[:, iu[0], iu[1]]])


class SFA:
    """Batch linear SFA: whiten (all non-degenerate dims), eigenvectors of cov(dz), slowest first."""

    def __init__(self, out, floor=1e-7):
        self.out, self.floor = out, floor

    def fit(self, F):
        self.mean = F.mean(0)
        C = np.cov((F - self.mean).T.astype(np.float64))
        lam, V = np.linalg.eigh(C)
        keep = lam > self.floor * lam.max()
        S = V[:, keep] / np.sqrt(lam[keep])
        Z = (F - self.mean) @ S
        dZ = np.diff(Z, axis=0)
        dl, M = np.linalg.eigh(dZ.T @ dZ / len(dZ))
        self.delta = dl[: self.out]
        self.W = (S @ M[:, : self.out]).astype(np.float32)
        return self

    def __call__(self, F):
        return (F - self.mean) @ self.W


def auc(score, pos):
    """AUC of score for pos (bool) against ~pos, ties averaged."""
    s = np.asarray(score, np.float64)
    order = np.argsort(s, kind="mergesort")
    ranks = np.empty(len(s))
    ss = s[order]
    i = 0
    while i < len(ss):
        j = i
        while j + 1 < len(ss) and ss[j + 1] == ss[i]:
            j += 1
        ranks[order[i:j + 1]] = (i + j) / 2.0 + 1
        i = j + 1
    n1, n0 = pos.sum(), (~pos).sum()
    return (ranks[pos].sum() - n1 * (n1 + 1) / 2) / (n1 * n0)


def lda(F, y, ridge=1e-3):
    m1, m0 = F[y].mean(0), F[~y].mean(0)
    Sw = np.cov(F[y].T.astype(np.float64)) + np.cov(F[~y].T.astype(np.float64))
    Sw += ridge * np.trace(Sw) / len(Sw) * np.eye(len(Sw))
    return np.linalg.solve(Sw, (m1 - m0).astype(np.float64)).astype(np.float32)


def best_threshold(y, lab):
    """Sign and threshold maximising agreement of (s*y > thr) with lab."""
    best = (0.0, 1, 0.0)
    qs = np.quantile(y, np.linspace(0.01, 0.99, 197))
    for sgn in (1, -1):
        for q in qs:
            a = np.mean((sgn * y > sgn * q) == lab)
            if a > best[0]:
                best = (a, sgn, q)
    return best


# ---------------------------------------------------------------- candidates
# Each candidate is a factory: fit(frames_for_unsupervised_fit, rng) -> transform(frames) -> features.
# SFA/LDA on top of the features are done by the harness.

class FullFrame:
    """Full-frame PCA whitening to k dims, optionally quadratic expansion."""

    def __init__(self, k, quadratic, eye=None):
        self.k, self.quadratic, self.eye = k, quadratic, eye

    def _rows(self, X):
        if self.eye is not None:
            X = X[:, self.eye:self.eye + 1]
        return as_float(X, self.crop)

    crop = None

    def fit(self, X, rng):
        sub = X[rng.choice(len(X), min(len(X), 6000), replace=False)]
        self.wh = Whiten(self.k).fit(self._rows(sub), rng)
        return self

    def __call__(self, X):
        out = []
        for i in range(0, len(X), 2000):
            Z = self.wh(self._rows(X[i:i + 2000]))
            out.append(quad(Z) if self.quadratic else Z)
        return np.vstack(out)


class Patches:
    """Patch hierarchy: each eye cut into ph x pw patches; per patch PCA-k whitening, quadratic
    expansion, batch SFA to m outputs (stage 1); then the concatenated outputs -> PCA-k2 whitening
    -> optional quadratic expansion (stage 2). `stage1_only` returns the stage-1 outputs."""

    def __init__(self, ph, pw, k=6, m=3, k2=20, quadratic2=True, stage1_only=False,
                 stage1_quadratic=True, stage1_sfa=True, floor=1e-3, min_share=0.01):
        self.ph, self.pw, self.k, self.m, self.k2 = ph, pw, k, m, k2
        self.floor, self.min_share = floor, min_share
        self.quadratic2, self.stage1_only = quadratic2, stage1_only
        self.stage1_quadratic, self.stage1_sfa = stage1_quadratic, stage1_sfa

    def slices(self, H, W):
        return [(slice(r, r + self.ph), slice(c, c + self.pw))
                for r in range(0, H - self.ph + 1, self.ph) for c in range(0, W - self.pw + 1, self.pw)]

    def fit(self, X, rng):
        self.sl = self.slices(X.shape[2], X.shape[3])
        sub = rng.choice(len(X), min(len(X), 6000), replace=False)
        # Patches whose pixel variance is below min_share of the busiest patch's (background) are
        # left out; whitening and SFA drop directions below `floor` of their largest eigenvalue.
        var = np.array([as_float(X[sub], s).var(0).sum() for s in self.sl])
        self.sl = [s for s, v in zip(self.sl, var) if v >= self.min_share * var.max()]
        self.units = []
        S1 = []
        for s in self.sl:
            P = as_float(X, s)
            wh = Whiten(self.k, self.floor).fit(P[sub], rng)
            Z = wh(P)
            E = quad(Z) if self.stage1_quadratic else Z
            sfa = SFA(self.m, self.floor).fit(E) if self.stage1_sfa else None
            self.units.append((wh, sfa))
            S1.append(sfa(E) if sfa else E)
        S1 = np.hstack(S1)
        if not self.stage1_only:
            self.wh2 = Whiten(self.k2).fit(S1, rng)
        return self

    def stage1(self, X):
        out = []
        for s, (wh, sfa) in zip(self.sl, self.units):
            Z = wh(as_float(X, s))
            E = quad(Z) if self.stage1_quadratic else Z
            out.append(sfa(E) if sfa else E)
        return np.hstack(out)

    def __call__(self, X):
        res = []
        for i in range(0, len(X), 4000):
            S1 = self.stage1(X[i:i + 4000])
            if self.stage1_only:
                res.append(S1)
                continue
            Z = self.wh2(S1)
            res.append(quad(Z) if self.quadratic2 else Z)
        return np.vstack(res)


def cropped(enc):
    enc.crop = (slice(10, 60), slice(5, 65))
    return enc


def kurtosis_pick(enc, j):
    enc.topple_pick = j
    return enc


def excess_kurtosis(y):
    c = y - y.mean()
    return np.mean(c ** 4) / np.mean(c ** 2) ** 2 - 3.0


CANDIDATES = {
    "linear_pca10": lambda: FullFrame(10, False),
    "linear_pca20": lambda: FullFrame(20, False),
    "linear_pca40": lambda: FullFrame(40, False),
    # "more detail where the hand meets the cup": the PCA spent on a fixed window of each eye
    # (rows 10-59, columns 5-64 of 75 x 100: the 3 x 3 cells around the cup's home, where the hand
    # holds it and where it lies), the rest of the frame left out
    "crop_lin10": lambda: cropped(FullFrame(10, False)),
    "crop_quad10": lambda: cropped(FullFrame(10, True)),
    "crop_lin20": lambda: cropped(FullFrame(20, False)),
    # the topple feature chosen label-free among the 3 slowest: the one of lowest excess kurtosis
    # (kurtosis_select's rule: a two-state signal scores about -2)
    "linear_pca20_k3": lambda: kurtosis_pick(FullFrame(20, False), 3),
    "quad_pca15_k3": lambda: kurtosis_pick(FullFrame(15, True), 3),
    "quad_pca10": lambda: FullFrame(10, True),
    "quad_pca15": lambda: FullFrame(15, True),
    "quad_pca20": lambda: FullFrame(20, True),
    "patch15x20_s1": lambda: Patches(15, 20, stage1_only=True),
    "patch15x20_h": lambda: Patches(15, 20),
    "patch15x20_h_lin2": lambda: Patches(15, 20, quadratic2=False),
    "patch25x25_h": lambda: Patches(25, 25),
    "patch15x20_pca_s1": lambda: Patches(15, 20, stage1_only=True, stage1_quadratic=False,
                                         stage1_sfa=False),
    "patch15x20_pcaquad_s1": lambda: Patches(15, 20, stage1_only=True, stage1_sfa=False),
}


# Online candidates: skillab encoder sections (YAML), learned with one update per frame in time order
# through the real plugins. "features" is the section whose outputs the supervised readout sees, "full"
# the whole encoder whose first output is the slow feature.
ONLINE = {
    "online_incsfa": {"features": "plugin: incsfa\nmax_whitening_dim: 10\noutput_dim: 10\n",
                      "full": "plugin: incsfa\n"},
    "online_incsfa15": {"features": "plugin: incsfa\nmax_whitening_dim: 15\noutput_dim: 15\n",
                        "full": "plugin: incsfa\nmax_whitening_dim: 15\n"},
    "online_incsfa20": {"features": "plugin: incsfa\nmax_whitening_dim: 20\noutput_dim: 20\n",
                        "full": "plugin: incsfa\nmax_whitening_dim: 20\n"},
    "online_incsfa_quadratic_incsfa": {
        "features": "plugin: chain\nstages: [incsfa, quadratic]\n"
                    "incsfa: {max_whitening_dim: 10, output_dim: 10}\n",
        "full": "plugin: chain\nstages: [incsfa, quadratic, sfa2]\n"
                "incsfa: {max_whitening_dim: 10, output_dim: 10}\n"
                "sfa2: {plugin: incsfa, max_whitening_dim: 65, variance_share: 1.0, output_dim: 1}\n"},
    "online_ccipca_quadratic_sfa": {
        "features": "plugin: chain\nstages: [ccipca, quadratic]\nccipca: {output_dim: 10}\n",
        "full": "configs/encoder/ccipca_quadratic_sfa.yaml"},
    "online_ccipca15_quadratic_sfa": {
        "features": "plugin: chain\nstages: [ccipca, quadratic]\nccipca: {output_dim: 15}\n",
        "full": "plugin: chain\nstages: [ccipca, quadratic, batch_sfa]\nccipca: {output_dim: 15}\n"
                "batch_sfa: {window: 0, refit_every: 500, max_whitening_dim: 135, variance_share: 0.999}\n"},
    "online_ccipca_quadratic_incsfa": {
        "features": "plugin: chain\nstages: [ccipca, quadratic]\nccipca: {output_dim: 10}\n",
        "full": "plugin: chain\nstages: [ccipca, quadratic, incsfa]\nccipca: {output_dim: 10}\n"
                "incsfa: {max_whitening_dim: 65, variance_share: 1.0, amnesic: 0.0}\n"},
}


def online_encoder(root, spec, seed):
    import skillab
    if spec.endswith(".yaml"):
        spec = open(os.path.join(root, spec)).read()
    return skillab.encoder("chain" if "plugin: chain" in spec else "incsfa", spec, seed=seed)


def train_online(enc, X):
    for i in range(0, len(X), 2000):
        enc.train(as_float(X[i:i + 2000]), continues=i > 0)
    return enc


def held_lying(L):
    """The frames with the cup held or lying, and which of them are held."""
    m = L["cup_grasped"] | L["cup_toppled"]
    return m, L["cup_grasped"][m]


def encode_online(enc, X):
    return np.vstack([enc.encode(as_float(X[i:i + 2000])) for i in range(0, len(X), 2000)])


def evaluate_online(name, data, seeds, root):
    tr, te = seeds
    spec = ONLINE[name]
    res = {"candidate": name}
    Xex, Lex = data[("explore", tr)]
    Xsc, Lsc = data[("scripted", tr)]
    Xsc1, Lsc1 = data[("scripted", te)]
    Xex1, Lex1 = data[("explore", te)]
    feat = train_online(online_encoder(root, spec["features"], tr), np.concatenate([Xex, Xsc]))
    Fsc = encode_online(feat, Xsc)
    m, y = held_lying(Lsc)
    w = lda(Fsc[m], y)
    Fsc1 = encode_online(feat, Xsc1)
    m1, y1 = held_lying(Lsc1)
    res["auc_lda"] = auc(Fsc1[m1] @ w, y1)
    res["auc_lda_train"] = auc(Fsc[m] @ w, y)
    Fex1 = encode_online(feat, Xex1)
    me1, ye1 = held_lying(Lex1)
    res["auc_lda_ex"] = auc(Fex1[me1] @ w, ye1)
    res["dim"] = int(Fsc.shape[1])
    # unsupervised: the full encoder learned online on the explore stream alone
    full = train_online(online_encoder(root, spec["full"], tr), Xex)
    a = auc(encode_online(full, Xsc1)[m1][:, 0], y1)
    res["auc_sfa"] = res["auc_sfa_first"] = max(a, 1 - a)
    # topple: the full encoder learned online on the train seed's random walk
    Xw, Lw = data[("walk", tr)]
    Xw1, Lw1 = data[("walk", te)]
    full = online_encoder(root, spec["full"], tr)
    t0 = time.process_time()
    train_online(full, Xw)
    res["us_frame"] = 1e6 * (time.process_time() - t0) / len(Xw)
    acc, sgn, thr = best_threshold(encode_online(full, Xw)[:, 0], Lw["cup_toppled"])
    yw1 = encode_online(full, Xw1)[:, 0]
    res["topple"] = float(np.mean((sgn * yw1 > sgn * thr) == Lw1["cup_toppled"]))
    res["topple_train"] = acc
    return res


def evaluate(name, data, seeds, rng_seed, sfa_out):
    tr, te = seeds
    rng = np.random.Generator(np.random.PCG64(rng_seed))
    res = {"candidate": name}

    # --- near-cup: unsupervised parts fitted on the train seed's explore stream + scripted frames
    Xex, Lex = data[("explore", tr)]
    Xsc, Lsc = data[("scripted", tr)]
    enc = CANDIDATES[name]().fit(np.concatenate([Xex, Xsc]), rng)
    Fsc = enc(Xsc)
    m, y = held_lying(Lsc)
    w = lda(Fsc[m], y)
    Xsc1, Lsc1 = data[("scripted", te)]
    t0 = time.process_time()
    Fsc1 = enc(Xsc1)
    res["us_frame"] = 1e6 * (time.process_time() - t0) / len(Xsc1)
    m1, y1 = held_lying(Lsc1)
    res["auc_lda"] = auc(Fsc1[m1] @ w, y1)
    res["auc_lda_train"] = auc(Fsc[m] @ w, y)
    Xex1, Lex1 = data[("explore", te)]
    Fex1 = enc(Xex1)
    me1, ye1 = held_lying(Lex1)
    res["auc_lda_ex"] = auc(Fex1[me1] @ w, ye1) if 0 < ye1.sum() < len(ye1) else float("nan")
    res["n_held_lying_test"] = [int(y1.sum()), int((~y1).sum())]
    # unsupervised: SFA on the explore stream's features
    Fex = enc(Xex)
    sfa = SFA(sfa_out).fit(Fex)
    Ytr = sfa(Fsc)[m]
    a_tr = [max(auc(Ytr[:, j], y), 1 - auc(Ytr[:, j], y)) for j in range(sfa_out)]
    j = int(np.argmax(a_tr))
    Yte = sfa(Fsc1)[m1][:, j]
    a = auc(Yte, y1)
    res["auc_sfa"] = max(a, 1 - a)
    res["auc_sfa_first"] = max(auc(sfa(Fsc1)[m1][:, 0], y1), 1 - auc(sfa(Fsc1)[m1][:, 0], y1))
    res["sfa_pick"] = j
    # --- topple: fitted on the train seed's random walk alone
    Xw, Lw = data[("walk", tr)]
    Xw1, Lw1 = data[("walk", te)]
    encw = CANDIDATES[name]().fit(Xw, rng)
    Fw = encw(Xw)
    pick = getattr(encw, "topple_pick", 1)
    sw = SFA(pick).fit(Fw)
    Yw = sw(Fw)
    j = int(np.argmin([excess_kurtosis(Yw[:, i]) for i in range(pick)])) if pick > 1 else 0
    res["topple_feature"] = j
    yw = Yw[:, j]
    acc, sgn, thr = best_threshold(yw, Lw["cup_toppled"])
    yw1 = sw(encw(Xw1))[:, j]
    res["topple"] = float(np.mean((sgn * yw1 > sgn * thr) == Lw1["cup_toppled"]))
    res["topple_train"] = acc
    res["topple_oracle_thr"] = best_threshold(yw1, Lw1["cup_toppled"])[0]
    res["dim"] = int(Fsc.shape[1])
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--train-seed", type=int, default=0, help="world seed the encoders and readouts are fitted on")
    ap.add_argument("--test-seed", type=int, default=1, help="world seed the numbers are measured on")
    ap.add_argument("--frames", type=int, default=20000, help="frames per stream and seed")
    ap.add_argument("--cache", default="/tmp/skillab_encoder_probe", help="directory of the cached frames")
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."),
                    help="the repository (for configs/experiment/*.yaml)")
    ap.add_argument("--candidates", default=",".join(list(CANDIDATES) + list(ONLINE)),
                    help="comma-separated candidates: batch " + ", ".join(CANDIDATES) +
                    "; online (the real plugins, one update per frame) " + ", ".join(ONLINE))
    ap.add_argument("--sfa-out", type=int, default=5, help="slow features the unsupervised check looks among")
    ap.add_argument("--collect-only", action="store_true", help="only collect (cache) the frames")
    ap.add_argument("--json", help="also write the results as JSON lines to this file")
    ap.add_argument("--report-test-seeds", action="store_true",
                    help="allow seeds >= 100 (the test seeds): only to report a choice made on seeds 0-9")
    a = ap.parse_args()
    if (a.train_seed >= 100 or a.test_seed >= 100) and not a.report_test_seeds:
        ap.error("seeds 100 and above are test seeds: choose on development seeds 0-9 "
                 "(--report-test-seeds to report a choice already made)")
    seeds = (a.train_seed, a.test_seed)
    data = {}
    for st in ("scripted", "explore", "walk"):
        for s in seeds:
            data[(st, s)] = load(a.root, a.cache, st, s, a.frames)
    for (st, s), (X, L) in sorted(data.items()):
        print(f"# {st} seed {s}: " + ", ".join(f"{k} {L[k].mean():.3f}" for k in LABELS), file=sys.stderr)
    if a.collect_only:
        return
    cols = ["candidate", "dim", "auc_lda", "auc_lda_train", "auc_lda_ex", "auc_sfa", "auc_sfa_first",
            "topple", "topple_train", "us_frame"]
    print("\t".join(cols))
    for name in a.candidates.split(","):
        if name in ONLINE:
            r = evaluate_online(name, data, seeds, a.root)
        else:
            r = evaluate(name, data, seeds, 12345, a.sfa_out)
        print("\t".join(f"{r[c]:.3f}" if isinstance(r[c], float) else str(r[c]) for c in cols), flush=True)
        if a.json:
            with open(a.json, "a") as f:
                f.write(json.dumps({k: (float(v) if isinstance(v, (np.floating, float)) else v)
                                    for k, v in r.items()}) + "\n")


if __name__ == "__main__":
    main()
