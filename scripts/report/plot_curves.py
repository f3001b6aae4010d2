#!/usr/bin/python3
"""Learning-curve figure for `caerl report` (Debian python3-matplotlib + python3-numpy).

Reads the tidy CSV written by the C++ side, with header

    panel,line,seed,step,return,complete

(extra columns are ignored, the order of the columns is free), and draws one panel per `panel`
(in order of first appearance), one line per `line` label (same colour for the same label in every
panel; legend order = order of first appearance): the mean over the finished seeds (`complete` = 1
on all their rows) of the evaluation return, with a translucent band of +-1 population standard
deviation. Seeds evaluated at different steps are put on the union of their steps by linear
interpolation, each within its own range (a seed does not count beyond its last evaluation).
Unfinished seeds (`complete` = 0 on any row) are never averaged in: each is drawn alone as a thin
dotted line of the same colour, ending where it stopped. The shared legend says how many seeds each
line has and how many are unfinished, e.g. `cae_td3 (3 seeds + 2 unfinished)`. `nan` returns are
skipped; the seed still counts.

    plot_curves.py CURVES_CSV --out FILE.png [--smooth K] [--title TEXT] [--columns C]
                   [--ylabel TEXT]

writes FILE.png (200 dpi) and FILE.pdf. `--smooth K` is a trailing moving average over the last K
evaluation points of each seed (fewer at the start of the curve), before averaging across seeds.
Input errors (missing file, missing columns, empty CSV, malformed row) are reported on one line of
stderr, naming the file (and line), with exit code 2.
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import (FixedLocator, FuncFormatter, MaxNLocator,  # noqa: E402
                               ScalarFormatter)

REQUIRED = ("panel", "line", "seed", "step", "return", "complete")

PANEL_W_IN = 3.3   # width of one panel, inches (one column of a two-column paper)
PANEL_H_IN = 2.6   # height of one panel, inches
FIG_W_MAX_IN = 7.0  # a full-width figure of a two-column paper: more panels get narrower
MIN_PANEL_W_IN = 2.2
PARTIAL_W = 0.7    # unfinished seeds, points
DPI = 200
LINE_W = 1.2       # mean lines, points

# Colour-blind-friendly qualitative palette (Okabe & Ito, without its yellow: too pale for a thin
# line on white), then more of matplotlib's tab10; after that the colours repeat with another
# dash pattern.
PALETTE = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"]
EXTRA = ["#8c564b", "#7f7f7f", "#bcbd22", "#9467bd", "#d62728", "#17becf"]
DASHES = ["-", "--", "-.", ":"]


class InputError(Exception):
    """An error in the input or the arguments: printed on one line, exit code 2."""


# ---------------------------------------------------------------------------------------------
# Reading


def read_curves(path):
    """Returns (panels, lines, runs): panel and line labels in order of first appearance, and
    runs[(panel, line)][seed] = {"steps": [...], "returns": [...] (finite only), "complete": bool},
    complete False when any row of that seed has complete = 0.
    """
    try:
        f = open(path, newline="", encoding="utf-8")
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror or e}")
    with f:
        reader = csv.reader(f)
        try:
            header = next(reader, None)
            while header is not None and not any(h.strip() for h in header):
                header = next(reader, None)  # leading blank lines
            if header is None:
                raise InputError(f"{path}: empty file (expected the header "
                                 f"'{','.join(REQUIRED)}')")
            header = [h.strip() for h in header]
            if header and header[0].startswith("\ufeff"):
                header[0] = header[0][1:]
            missing = [c for c in REQUIRED if c not in header]
            if missing:
                raise InputError(f"{path}: line {reader.line_num}: missing column(s) "
                                 f"{', '.join(missing)} (header is '{','.join(header)}', expected "
                                 f"'{','.join(REQUIRED)}')")
            dup = sorted({c for c in header if header.count(c) > 1 and c in REQUIRED})
            if dup:
                raise InputError(f"{path}: line {reader.line_num}: duplicate column(s) "
                                 f"{', '.join(dup)} in the header")
            col = {c: header.index(c) for c in REQUIRED}
            ncols = len(header)

            panels, lines, runs = [], [], {}
            panel_seen, line_seen = set(), set()
            seen_points = {}
            nonfinite = 0
            nrows = 0
            for row in reader:
                lineno = reader.line_num
                if not any(x.strip() for x in row):
                    continue  # blank line
                if len(row) != ncols:
                    raise InputError(f"{path}: line {lineno}: expected {ncols} fields, got "
                                     f"{len(row)}: '{','.join(row)}'")
                v = {c: row[i].strip() for c, i in col.items()}

                def bad(what, expected):
                    return InputError(f"{path}: line {lineno}: {what} '{v[what]}' is not "
                                      f"{expected}: '{','.join(row)}'")

                if not v["panel"]:
                    raise bad("panel", "a non-empty label")
                if not v["line"]:
                    raise bad("line", "a non-empty label")
                try:
                    seed = int(v["seed"])
                except ValueError:
                    raise bad("seed", "an integer")
                try:
                    step = int(v["step"])
                except ValueError:
                    raise bad("step", "an integer")
                try:
                    ret = float(v["return"])
                except ValueError:
                    raise bad("return", "a number")
                if v["complete"] not in ("0", "1"):
                    raise bad("complete", "0 or 1")
                complete = v["complete"] == "1"

                panel, line = v["panel"], v["line"]
                key = (panel, line, seed, step)
                if key in seen_points:
                    raise InputError(f"{path}: line {lineno}: second evaluation of panel "
                                     f"'{panel}', line '{line}', seed {seed} at step {step} "
                                     f"(first on line {seen_points[key]})")
                seen_points[key] = lineno
                nrows += 1
                if panel not in panel_seen:
                    panel_seen.add(panel)
                    panels.append(panel)
                if line not in line_seen:
                    line_seen.add(line)
                    lines.append(line)
                run = runs.setdefault((panel, line), {}).setdefault(
                    seed, {"steps": [], "returns": [], "complete": True})
                run["complete"] = run["complete"] and complete
                if math.isnan(ret):
                    continue
                if math.isinf(ret):
                    nonfinite += 1
                    continue
                run["steps"].append(step)
                run["returns"].append(ret)
        except csv.Error as e:
            raise InputError(f"{path}: line {reader.line_num}: {e}")
        except UnicodeDecodeError as e:
            raise InputError(f"{path}: not UTF-8 text ({e.reason})")
    if nrows == 0:
        raise InputError(f"{path}: no data rows after the header")
    if not any(r["steps"] for per_seed in runs.values() for r in per_seed.values()):
        raise InputError(f"{path}: no finite return in any row: nothing to plot")
    if nonfinite:
        print(f"plot_curves.py: warning: {path}: {nonfinite} infinite return(s) skipped",
              file=sys.stderr)
    return panels, lines, runs


# ---------------------------------------------------------------------------------------------
# Statistics


def trailing_mean(x, k):
    """Trailing moving average over the last k points (fewer at the start)."""
    if k <= 1 or len(x) < 2:
        return x
    c = np.concatenate(([0.0], np.cumsum(x)))
    i = np.arange(1, len(x) + 1)
    lo = np.maximum(0, i - k)
    return (c[i] - c[lo]) / (i - lo)


def seed_curve(run, smooth):
    """(steps, smoothed returns) of one seed in step order, or None without finite returns."""
    if not run["steps"]:
        return None
    s = np.asarray(run["steps"], dtype=np.int64)
    r = np.asarray(run["returns"], dtype=np.float64)
    order = np.argsort(s, kind="stable")
    return s[order], trailing_mean(r[order], smooth)


def curve(per_seed, smooth):
    """Mean and population std across the finished seeds, on the union of their evaluation
    steps: each seed linearly interpolated between its own evaluations, counted only within
    its own first..last step. Returns (steps, mean, std, n) or None when no finished seed has a
    finite return."""
    seeds = [seed_curve(run, smooth) for run in per_seed.values() if run["complete"]]
    seeds = [c for c in seeds if c is not None]
    if not seeds:
        return None
    steps = np.unique(np.concatenate([s for s, _ in seeds]))
    on_grid = []  # (where the seed counts, its values there)
    total = np.zeros(len(steps))
    n = np.zeros(len(steps), dtype=np.int64)
    for s, r in seeds:
        inside = (steps >= s[0]) & (steps <= s[-1])
        v = np.interp(steps[inside], s, r)
        on_grid.append((inside, v))
        total[inside] += v
        n[inside] += 1
    mean = total / n  # every step of the union lies in some seed's range: n >= 1
    sq = np.zeros(len(steps))
    for inside, v in on_grid:
        sq[inside] += (v - mean[inside]) ** 2
    return steps, mean, np.sqrt(sq / n), n


def seed_label(line, panels, runs):
    """`label (5 seeds)` / `label (3 seeds + 2 unfinished)`; when the panels differ, the range of
    the per-panel counts, e.g. `label (3-5 seeds + 0-2 unfinished)`."""
    counts = []
    for p in panels:
        per_seed = runs.get((p, line))
        if per_seed is None:
            continue
        partial = sum(1 for r in per_seed.values() if not r["complete"])
        counts.append((len(per_seed) - partial, partial))

    def rng(vals):
        lo, hi = min(vals), max(vals)
        return f"{lo}" if lo == hi else f"{lo}\u2013{hi}"

    full = [c[0] for c in counts]
    part = [c[1] for c in counts]
    if max(part) == 0:
        word = "seed" if max(full) == 1 else "seeds"
        return f"{line} ({rng(full)} {word})"
    if max(full) == 0:
        word = "seed" if max(part) == 1 else "seeds"
        return f"{line} ({rng(part)} unfinished {word})"
    word = "seed" if max(full) == 1 else "seeds"
    return f"{line} ({rng(full)} {word} + {rng(part)} unfinished)"


# ---------------------------------------------------------------------------------------------
# Drawing


def eng(x, _pos=None):
    """0, 500, 250k, 1M, 1.5M, 2.5M ..."""
    if x == 0:
        return "0"
    a = abs(x)
    for div, suffix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if a >= div:
            return f"{x / div:.3g}{suffix}"
    return f"{x:.3g}"


def style_of(i):
    colours = PALETTE + EXTRA
    return colours[i % len(colours)], DASHES[(i // len(colours)) % len(DASHES)]


def setup_rc():
    plt.rcParams.update({
        "font.family": "DejaVu Sans",
        "font.size": 8,
        "axes.titlesize": 9,
        "axes.labelsize": 8,
        "xtick.labelsize": 8,
        "ytick.labelsize": 8,
        "legend.fontsize": 8,
        "figure.titlesize": 9.5,
        "axes.linewidth": 0.6,
        "xtick.major.width": 0.6,
        "ytick.major.width": 0.6,
        "xtick.major.size": 2.5,
        "ytick.major.size": 2.5,
        "xtick.major.pad": 2,
        "ytick.major.pad": 2,
        "axes.titlepad": 4,
        "axes.labelpad": 2,
        "grid.linewidth": 0.4,
        "grid.alpha": 0.5,
        "grid.color": "#b0b0b0",
        "pdf.fonttype": 42,   # embed TrueType, not Type 3 (conference submission checks)
        "ps.fonttype": 42,
        "savefig.dpi": DPI,
    })


def layout(fig, axes, npan, handles, labels, title):
    """Tight layout, the title on top, and one shared legend that covers no panel: in the empty
    cells of the last row when there are some and the legend fits there, else below the panels
    with as many entries per row as fit the figure width."""
    renderer = fig.canvas.get_renderer()
    fig_w_px = fig.get_figwidth() * fig.dpi
    fig_h_px = fig.get_figheight() * fig.dpi
    tl = dict(pad=0.4, w_pad=0.8, h_pad=1.0)
    gap = 0.05 * fig.dpi  # 0.05 in, between the title or legend and the panels

    title_bottom = None
    if title:
        st = fig.suptitle(title, fontweight="bold", y=1.0 - 0.03 * fig.dpi / fig_h_px,
                          va="top")
        title_bottom = st.get_window_extent(renderer).y0 / fig_h_px

    def tight(bottom):
        # tight_layout for the panels, then lower their tops (titles included) under the title
        fig.tight_layout(rect=(0, bottom, 1, 1), **tl)
        if title_bottom is None:
            return
        over = max(ax.get_tightbbox(renderer).y1 for ax in axes[0] if ax.get_visible())
        shift = over / fig_h_px - (title_bottom - gap / fig_h_px)
        if shift > 0:
            fig.subplots_adjust(top=fig.subplotpars.top - shift)

    tight(0)

    def make(lcol, anchor, loc):
        # matplotlib fills legend columns first; order the entries so that they read by rows
        n = len(labels)
        lcol = math.ceil(n / math.ceil(n / lcol))  # same number of rows, rows as even as can be
        sizes = [len(c) for c in np.array_split(np.arange(n), lcol)]
        order = [r * lcol + c for c in range(lcol) for r in range(sizes[c])]
        return fig.legend([handles[i] for i in order], [labels[i] for i in order], loc=loc,
                          bbox_to_anchor=anchor, ncol=lcol,
                          frameon=False, handlelength=2.0, columnspacing=1.6,
                          handletextpad=0.5, borderaxespad=0.0, labelspacing=0.5)

    nrow, ncol = len(axes), len(axes[0])
    if nrow > 1 and npan < nrow * ncol:
        # empty cells at the end of the last row: the region from the first empty cell to the
        # right edge, as tall as the last row's panels
        first = axes[-1][npan % ncol].get_position()
        x0 = first.x0 - 0.02
        x1 = 1.0 - 0.01
        y0, y1 = first.y0, first.y1
        w_px, h_px = (x1 - x0) * fig_w_px, (y1 - y0) * fig_h_px
        for lcol in range(min(len(labels), 3), 0, -1):
            leg = make(lcol, ((x0 + x1) / 2, (y0 + y1) / 2), "center")
            ext = leg.get_window_extent(renderer)
            if ext.width <= w_px and ext.height <= h_px:
                return
            leg.remove()

    leg = None
    for lcol in range(len(labels), 0, -1):
        if leg is not None:
            leg.remove()
        leg = make(lcol, (0.5, 0.0), "lower center")
        if leg.get_window_extent(renderer).width <= fig_w_px * 0.98:
            break
    # Reserve room for the legend inside the figure: shrink the panel area from the bottom.
    leg_h = (leg.get_window_extent(renderer).height + 0.03 * fig.dpi) / fig_h_px
    tight(leg_h + gap / fig_h_px)
    leg.set_bbox_to_anchor((0.5, 0.03 * fig.dpi / fig_h_px), transform=fig.transFigure)


def plot(panels, lines, runs, out_png, smooth, title, columns, ylabel):
    setup_rc()
    npan = len(panels)
    ncol = max(1, min(columns if columns else min(npan, 3), npan))
    nrow = math.ceil(npan / ncol)
    # one panel: a column wide; more: at most a full two-column page wide, at 8 pt throughout
    panel_w = max(MIN_PANEL_W_IN, min(PANEL_W_IN, FIG_W_MAX_IN / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(panel_w * ncol, PANEL_H_IN * nrow),
                             squeeze=False)

    any_partial = False  # an unfinished seed drawn somewhere: the legend explains the dots
    for pi, panel in enumerate(panels):
        ax = axes[pi // ncol][pi % ncol]
        drawn, partial = [], []
        for li, line in enumerate(lines):
            per_seed = runs.get((panel, line))
            if per_seed is None:
                continue
            for run in per_seed.values():
                sc = None if run["complete"] else seed_curve(run, smooth)
                if sc is not None:
                    partial.append((li, sc[0], sc[1]))
            c = curve(per_seed, smooth)
            if c is None:
                continue
            steps, mean, std, _n = c
            drawn.append((li, steps, mean, std))
        # unfinished seeds: thin dotted lines under the means, each alone
        any_partial = any_partial or bool(partial)
        for li, steps, vals in partial:
            colour, _ = style_of(li)
            ax.plot(steps, vals, color=colour, linestyle=":", linewidth=PARTIAL_W, alpha=0.9,
                    zorder=2.5)
        # bands first, then every mean line on top of every band
        for li, steps, mean, std in drawn:
            colour, _ = style_of(li)
            ax.fill_between(steps, mean - std, mean + std, color=colour, alpha=0.18,
                            linewidth=0, zorder=2)
        for li, steps, mean, std in drawn:
            colour, dash = style_of(li)
            if len(steps) == 1:
                # a single evaluation: a point with a +-1 std error bar (a band would be a line)
                ax.errorbar(steps, mean, yerr=std, color=colour, linestyle="none",
                            elinewidth=0.8, capsize=2, zorder=3)
                ax.plot(steps, mean, color=colour, linestyle="none", marker="o", markersize=3,
                        zorder=3)
            else:
                ax.plot(steps, mean, color=colour, linestyle=dash, linewidth=LINE_W, zorder=3)
        if not drawn and not partial:
            ax.text(0.5, 0.5, "no finite returns", transform=ax.transAxes, ha="center",
                    va="center", color="0.4")
        ax.set_title(panel)
        ax.grid(True, zorder=0)
        ax.set_axisbelow(True)
        for side in ("top", "right"):
            ax.spines[side].set_visible(False)
        lo = min([d[1][0] for d in drawn] + [d[1][0] for d in partial], default=0)
        hi = max([d[1][-1] for d in drawn] + [d[1][-1] for d in partial], default=0)
        xmin, xmax = min(0, lo), hi  # curves start at step 0 unless the data start earlier
        if hi > lo:
            ax.set_xlim(xmin, xmax)
            ax.xaxis.set_major_locator(MaxNLocator(nbins=5, steps=[1, 2, 2.5, 5, 10]))
        else:  # every evaluation at one step
            half = max(1.0, abs(hi) * 0.1)
            ax.set_xlim(hi - half, hi + half)
            ax.xaxis.set_major_locator(FixedLocator([hi]))
        ax.xaxis.set_major_formatter(FuncFormatter(eng))
        ax.yaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))
        yfmt = ScalarFormatter(useOffset=False)
        yfmt.set_scientific(False)
        ax.yaxis.set_major_formatter(yfmt)
        # x label under the lowest panel of each column, y label on the first column
        if pi + ncol >= npan:
            ax.set_xlabel("environment steps")
        if pi % ncol == 0:
            ax.set_ylabel(ylabel)
    for pi in range(npan, nrow * ncol):
        axes[pi // ncol][pi % ncol].set_visible(False)

    # Legend proxies: every line of the data gets an entry, drawn anywhere or not.
    handles = []
    for li in range(len(lines)):
        colour, dash = style_of(li)
        handles.append(Line2D([], [], color=colour, linestyle=dash, linewidth=LINE_W))
    labels = [seed_label(line, panels, runs) for line in lines]
    if any_partial:
        handles.append(Line2D([], [], color="0.35", linestyle=":", linewidth=PARTIAL_W))
        labels.append("unfinished seed (not in the mean)")

    fig.align_ylabels([ax for row in axes for ax in row if ax.get_visible()])
    layout(fig, axes, npan, handles, labels, title)

    out_pdf = os.path.splitext(out_png)[0] + ".pdf"
    d = os.path.dirname(out_png)
    try:
        if d:
            os.makedirs(d, exist_ok=True)
        fig.savefig(out_png, dpi=DPI, metadata={"Software": None})
        fig.savefig(out_pdf, metadata={"Creator": None, "Producer": None,
                                       "CreationDate": None})
    except OSError as e:
        raise InputError(f"cannot write {e.filename or out_png}: {e.strerror or e}")
    plt.close(fig)
    return out_pdf


# ---------------------------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="plot_curves.py",
        description="Learning curves (mean over seeds, +-1 std band) from a caerl curves CSV "
                    "(panel,line,seed,step,return,complete). Writes FILE.png and FILE.pdf.")
    ap.add_argument("csv", metavar="CURVES_CSV", help="tidy curves CSV written by caerl report")
    ap.add_argument("--out", required=True, metavar="FILE.png",
                    help="output PNG (200 dpi); a PDF with the same stem is written next to it")
    ap.add_argument("--smooth", type=int, default=1, metavar="K",
                    help="trailing moving average over K evaluation points per seed, before "
                         "averaging across seeds (1 = none; default 1)")
    ap.add_argument("--title", default=None, metavar="TEXT", help="figure title (default none)")
    ap.add_argument("--columns", type=int, default=None, metavar="C",
                    help="panels per row (default min(#panels, 3); the figure is at most "
                         f"{FIG_W_MAX_IN:g} in wide unless panels would get narrower than "
                         f"{MIN_PANEL_W_IN:g} in)")
    ap.add_argument("--ylabel", default="average return", metavar="TEXT",
                    help="y-axis label (default 'average return')")
    args = ap.parse_args(argv)
    if args.smooth < 1:
        ap.error(f"--smooth must be >= 1, got {args.smooth}")
    if args.columns is not None and args.columns < 1:
        ap.error(f"--columns must be >= 1, got {args.columns}")
    if not args.out.lower().endswith(".png"):
        ap.error(f"--out must name a .png file (the PDF is written next to it), got '{args.out}'")

    try:
        panels, lines, runs = read_curves(args.csv)
        out_pdf = plot(panels, lines, runs, args.out, args.smooth, args.title, args.columns,
                       args.ylabel)
    except InputError as e:
        print(f"plot_curves.py: error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {args.out} and {out_pdf}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
