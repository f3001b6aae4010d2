#!/usr/bin/python3
"""The attention of a CAE-TD3 actor's observation encoder over one evaluation episode
(`caerl eval RUN_DIR --attention FILE.png` writes the data and calls this).

  plot_attention.py WEIGHTS.csv STEPS.csv --out FILE.png --steps T --features D [--title TEXT]

WEIGHTS.csv: step,query,<key tokens...>: one row per step (of the episode; the steps of a random
prefix, where the policy does not act, have none) and query token, its attention weights
over the key tokens (a row sums to 1; the mean over the heads of the first attention layer).
Key tokens are ordered oldest history step first, then by feature: token t*D + d.
STEPS.csv: the episode's steps as `caerl eval --trajectory` writes them (episode,t,obs_*,...).

(a) attention mass by history offset x feature: for each step the mean over the queries of the
    weight each key gets (a distribution over the keys), averaged over the episode;
(b) the same mass summed over the features, per history offset, against the step of the
    episode, under the observation traces.
"""
import argparse
import csv
import sys

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("weights")
    ap.add_argument("steps")
    ap.add_argument("--out", required=True)
    ap.add_argument("--steps", dest="T", type=int, required=True, help="history steps N + 1")
    ap.add_argument("--features", dest="D", type=int, required=True, help="features per step (1: time tokens)")
    ap.add_argument("--title", default="")
    a = ap.parse_args()

    with open(a.weights) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    L = len(header) - 2
    if L != a.T * a.D:
        sys.exit(f"{a.weights}: {L} key columns, expected steps x features = {a.T * a.D}")
    n_steps = len(body) // L
    step_of = np.array([int(r[0]) for r in body[::L]])  # the episode step of each recorded act
    w = np.array([[float(x) for x in r[2:]] for r in body], dtype=np.float64).reshape(n_steps, L, L)
    sums = w.sum(axis=2)
    if not np.allclose(sums, 1.0, atol=1e-4):
        sys.exit(f"{a.weights}: a query's weights do not sum to 1 (max deviation {np.abs(sums - 1).max():.2g})")
    mass = w.mean(axis=1).reshape(n_steps, a.T, a.D)  # per step: where the queries look, [T, D]

    with open(a.steps) as f:
        traj = list(csv.reader(f))
    cols = traj[0]
    obs_cols = [i for i, c in enumerate(cols) if c.startswith("obs_")]
    obs = np.array([[float(r[i]) for i in obs_cols] for r in traj[1:]], dtype=np.float64)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    offsets = [("t" if k == a.T - 1 else f"t-{a.T - 1 - k}") for k in range(a.T)]
    fig = plt.figure(figsize=(11, 6.5), constrained_layout=True)
    grid = fig.add_gridspec(2, 2, width_ratios=[1, 2.2], height_ratios=[1, 1.2])
    ax_a = fig.add_subplot(grid[:, 0])
    im = ax_a.imshow(mass.mean(axis=0), aspect="auto", cmap="viridis", origin="upper")
    ax_a.set_yticks(range(a.T))
    ax_a.set_yticklabels(offsets)
    ax_a.set_xticks(range(a.D))
    ax_a.set_xticklabels([f"f{d}" for d in range(a.D)] if a.D > 1 else ["all"])
    ax_a.set_xlabel("feature of the encoded stream")
    ax_a.set_ylabel("history offset")
    ax_a.set_title("(a) attention mass (episode mean)")
    fig.colorbar(im, ax=ax_a, shrink=0.8, label="share of the attention")

    ax_o = fig.add_subplot(grid[0, 1])
    x = np.arange(len(obs))
    for j in range(obs.shape[1]):
        ax_o.plot(x, obs[:, j], lw=0.8, label=f"obs_{j}")
    ax_o.set_ylabel("observation")
    ax_o.set_title("observations of the episode")
    if obs.shape[1] <= 12:
        ax_o.legend(fontsize=7, ncol=min(6, obs.shape[1]), loc="upper right")
    ax_b = fig.add_subplot(grid[1, 1], sharex=ax_o)
    per_offset = mass.sum(axis=2)  # [steps, T]
    ax_b.stackplot(step_of, per_offset.T, labels=offsets)
    ax_b.set_ylim(0, 1)
    ax_b.set_xlabel("step of the episode")
    ax_b.set_ylabel("attention by history offset")
    ax_b.set_title("(b) attention per history offset")
    ax_b.legend(fontsize=7, ncol=a.T, loc="upper right")
    if a.title:
        fig.suptitle(a.title)
    fig.savefig(a.out, dpi=110)


if __name__ == "__main__":
    main()
