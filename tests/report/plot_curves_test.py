#!/usr/bin/python3
"""scripts/report/plot_curves.py: the mean and band are over finished seeds only, seeds on
different evaluation grids are interpolated within their own ranges, unfinished seeds are drawn
apart and counted in the legend, and a whole figure is written. Exit 77 (ctest: skipped) without
numpy/matplotlib (scripts/setup.sh installs them)."""
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts", "report"))
try:
    import numpy as np
    import plot_curves as pc
except ImportError as e:  # pragma: no cover
    print(f"skipped: {e}")
    sys.exit(77)

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print(f"FAILED: {what}")


def run(steps, returns, complete=True):
    return {"steps": list(steps), "returns": list(returns), "complete": complete}


# two finished seeds on one grid, one unfinished seed far off: the mean ignores the unfinished one
per_seed = {0: run([0, 100, 200], [-300, -200, -100]),
            1: run([0, 100, 200], [-100, 0, 100]),
            2: run([0, 100], [5000, 5000], complete=False)}
steps, mean, std, n = pc.curve(per_seed, 1)
check(list(steps) == [0, 100, 200], f"steps {list(steps)}")
check(np.allclose(mean, [-200, -100, 0]), f"mean over finished seeds only: {mean}")
check(np.allclose(std, [100, 100, 100]), f"population std: {std}")
check(list(n) == [2, 2, 2], f"n {list(n)}")

# only unfinished seeds: no mean line at all
check(pc.curve({0: run([0, 100], [1, 2], complete=False)}, 1) is None, "no mean without a finished seed")

# different grids: seed 1 evaluated every 200 steps, interpolated at 100; seed 0 stops at 200
per_seed = {0: run([0, 100, 200], [0, 10, 20]), 1: run([0, 200, 400], [0, 40, 80])}
steps, mean, std, n = pc.curve(per_seed, 1)
check(list(steps) == [0, 100, 200, 400], f"union of grids: {list(steps)}")
check(np.allclose(mean, [0, 15, 30, 80]), f"interpolated mean: {mean}")
check(list(n) == [2, 2, 2, 1], f"a seed counts within its own range only: {list(n)}")

# a seed with one evaluation counts at that step only; a zero-width band is fine
steps, mean, std, n = pc.curve({0: run([100], [5.0]), 1: run([0, 100, 200], [1.0, 3.0, 5.0])}, 1)
check(list(steps) == [0, 100, 200] and list(n) == [1, 2, 1], f"single-evaluation seed: {list(steps)} {list(n)}")
check(np.allclose(mean, [1, 4, 5]) and np.allclose(std, [0, 1, 0]), f"single-evaluation seed: {mean} {std}")

# the legend counts unfinished seeds
runs = {("Pendulum-v1", "rmf"): {0: run([0], [1], False), 1: run([0], [1], False)},
        ("Pendulum-v1", "cae_td3"): {0: run([0], [1]), 1: run([0], [1]), 2: run([0], [1], False)}}
check(pc.seed_label("rmf", ["Pendulum-v1"], runs) == "rmf (2 unfinished seeds)", pc.seed_label("rmf", ["Pendulum-v1"], runs))
check(pc.seed_label("cae_td3", ["Pendulum-v1"], runs) == "cae_td3 (2 seeds + 1 unfinished)",
      pc.seed_label("cae_td3", ["Pendulum-v1"], runs))

# a whole figure from a CSV: five panels fit a two-column page (at most 7 in wide)
with tempfile.TemporaryDirectory() as d:
    csv_path = os.path.join(d, "curves.csv")
    with open(csv_path, "w") as f:
        f.write("panel,line,seed,step,return,complete\n")
        for panel in ["Ant-v4", "Pendulum-v1", "Hopper-v4", "Walker2d-v4", "InvertedPendulum-v4"]:
            for line, complete in [("cae_td3", 1), ("rmf", 0)]:
                for seed in range(3):
                    last = 1000 if complete else 600
                    for step in range(0, last + 1, 100):
                        f.write(f"{panel},{line},{seed},{step},{-1000 + step + 10 * seed},{complete}\n")
        # a panel with unfinished seeds only, one of them with a NaN evaluation
        f.write("Extra-v0,rmf,0,0,-5,0\nExtra-v0,rmf,0,100,nan,0\nExtra-v0,rmf,0,200,-3,0\n")
    png = os.path.join(d, "curves.png")
    rc = pc.main([csv_path, "--out", png, "--smooth", "2"])
    check(rc == 0, f"plot_curves exit code {rc}")
    check(os.path.getsize(png) > 10000 and os.path.exists(os.path.join(d, "curves.pdf")), "png and pdf written")
    from matplotlib import image
    h, w = image.imread(png).shape[:2]
    check(w / pc.DPI <= pc.FIG_W_MAX_IN + 0.01, f"figure {w / pc.DPI:.2f} in wide")
    check(h < w, f"figure {w}x{h} px: 3 columns x 2 rows plus legend")
    # no unfinished seed with a finite point: no legend entry for the dotted lines
    only_done = os.path.join(d, "done.csv")
    with open(only_done, "w") as f:
        f.write("panel,line,seed,step,return,complete\nP,a,0,0,1,1\nP,a,0,100,2,1\nP,b,0,0,nan,0\n")
    panels, lines, runs = pc.read_curves(only_done)
    check(not any(not r["complete"] and r["steps"] for per_seed in runs.values() for r in per_seed.values()),
          "the NaN-only unfinished seed has no finite point")
    check(pc.main([only_done, "--out", os.path.join(d, "done.png")]) == 0, "plot without drawable unfinished seeds")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all plot_curves checks passed")
