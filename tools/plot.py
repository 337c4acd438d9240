#!/usr/bin/env python3
"""Draws the figures of docs/images with matplotlib (Debian: python3-matplotlib).

  tools/plot.py scaling BENCH.json OUT.png [--title T]     median GPU times against grid N or pixels
  tools/plot.py pareto BENCH.json OUT.png [--title T] [--against reference|first]
                                                           relative RMSE against frame time, Pareto front
                                                           (first: against each scene's first configuration,
                                                           e.g. full detail before a lod_pixels sweep)
  tools/plot.py paper-table TABLE.tsv OUT.png [--title T]  error and frame time against slabs K

BENCH.json is what `lightshafts-bench --json` writes (Google Benchmark's JSON): `scaling` draws the
scaling fits under its "lightshafts" key (a sweep of grid or size), `pareto` its configurations'
relative_rmse and pareto counters (--accuracy). TABLE.tsv is tools/paper_table.sh's table.
All axes are log-log. Exit codes: 0 ok, 2 bad input (nothing to plot), 1 the PNG cannot be written.
"""
import argparse
import csv
import json
import math
import re
import statistics
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 (after the backend)
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import FixedLocator, FuncFormatter, LogFormatter, NullLocator  # noqa: E402

X_LABEL = {"grid": "surface grid N [vertices per side]", "size": "image size [pixels]"}
X_SYMBOL = {"grid": "N", "size": r"\mathrm{pixels}"}
TO_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
# What libbenchmark appends to a benchmark's name ("/iterations:1/repeats:3/manual_time").
LIBRARY_SUFFIX = re.compile(r"(/(iterations|repeats|min_time|threads):[^/]*|/manual_time|/process_time|/real_time)+$")


def fail(message):
    print(f"plot.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"cannot read {path}: {e}")


def device_line(doc):
    ctx = doc.get("context", {})
    parts = [ctx.get("lightshafts_device", "")]
    if ctx.get("num_cpus"):
        parts.append(f"{ctx['num_cpus']} CPUs")
    return ", ".join(p for p in parts if p)


class PlainLogFormatter(LogFormatter):
    """matplotlib's choice of the log ticks that get a label, written as plain numbers (20, 0.05)."""

    def __call__(self, x, pos=None):
        return f"{x:g}" if super().__call__(x, pos) else ""


def log_axes(ax):
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(PlainLogFormatter())
        axis.set_minor_formatter(PlainLogFormatter(labelOnlyBase=False, minor_thresholds=(2, 0.5)))
    ax.grid(True, which="both", alpha=0.3)


def log_ticks_at(axis, values):
    """Ticks at the measured values of a log axis (grid N, pixels, slabs K), instead of decades."""
    axis.set_major_locator(FixedLocator(sorted(set(values))))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}" if v == round(v) else f"{v:g}"))
    axis.set_minor_locator(NullLocator())


def fitted(points, exponent):
    """The least-squares line of log y on log x with the given slope, at the points' x."""
    b = statistics.fmean(math.log(y) - exponent * math.log(x) for x, y in points)
    return [math.exp(b) * x**exponent for x, _ in points]


def plot_scaling(doc, title):
    fits = doc.get("lightshafts", {}).get("fits", [])
    if not fits:
        fail("no scaling fits in the file: sweep grid or size over two values or more (lightshafts-bench --sweep)")
    keys = [k for k in ("grid", "size") if any(f["key"] == k for f in fits)]
    fig, axes = plt.subplots(1, len(keys), figsize=(8 * len(keys), 5.6), squeeze=False)
    for ax, key in zip(axes[0], keys):
        group = [f for f in fits if f["key"] == key]
        several = len({(f["preset"], f["fixed"]) for f in group}) > 1
        for f in group:
            x, y = zip(*f["points"])
            label = rf"{f['quantity']} $\propto {X_SYMBOL[key]}^{{{f['exponent']:.2f}}}$"
            if several:
                label = f"{f['preset']} {f['fixed']}: {label}"
            (line,) = ax.plot(x, y, "o-", label=label)
            ax.plot(x, fitted(f["points"], f["exponent"]), "--", color=line.get_color(), linewidth=0.8)
        log_axes(ax)
        log_ticks_at(ax.xaxis, [p[0] for f in group for p in f["points"]])
        ax.set_xlabel(X_LABEL[key])
        ax.set_ylabel("median GPU time [ms]")
        ax.set_title(device_line(doc), fontsize=9)
        ax.legend(title="measured (dashed: least-squares fit)", fontsize=9, title_fontsize=9)
    fig.suptitle(title or "GPU time against " + " and ".join("the grid N" if k == "grid" else "the image size" for k in keys))
    return fig


def configuration(run_name):
    return LIBRARY_SUFFIX.sub("", run_name)


def configurations(doc):
    """Per configuration, in order: the median row (libbenchmark's, or the median of the frames'
    real_time where it wrote no aggregates, as with --reps 1) with real_time in ms."""
    frames, medians = defaultdict(list), {}
    for row in doc.get("benchmarks", []):
        if row.get("run_type") == "aggregate":
            if row.get("aggregate_name") == "median":
                medians[row["run_name"]] = row
        else:
            frames[row["run_name"]].append(row)
    out = []
    for run in dict.fromkeys(list(frames) + list(medians)):
        row = dict(medians.get(run) or frames[run][0])
        if run not in medians:
            row["real_time"] = statistics.median(f["real_time"] for f in frames[run])
        row["real_time"] *= TO_MS[row.get("time_unit", "ns")]
        out.append((configuration(run), row))
    return out


def front_of(points):
    """The (time, error) points that no other point beats in both."""
    return [(t, e) for t, e in points if not any(ot <= t and oe <= e and (ot, oe) != (t, e) for ot, oe in points)]


def plot_pareto(doc, title, against="reference"):
    # The shader=trivial / count variants time the geometry without the method's image: no error point.
    rows = [(n, r) for n, r in configurations(doc)
            if "relative_rmse" in r and "/shader:trivial" not in n and "/shader:count" not in n]
    if not rows:
        fail("no relative_rmse counters in the file: run lightshafts-bench with --accuracy")
    key = "relative_rmse" if against == "reference" else "relative_rmse_vs_first"
    if any(key not in r for _, r in rows):
        fail(f"no {key} counters in the file: rerun lightshafts-bench --accuracy")
    presets = list(dict.fromkeys(n.split("/")[0] for n, _ in rows))
    fig, ax = plt.subplots(figsize=(8.5, 5.8))
    for i, preset in enumerate(presets):
        colour = f"C{i}"
        mine = [(n, r) for n, r in rows if n.split("/")[0] == preset]
        if against == "reference":
            points = [(r["real_time"], max(r[key], 1e-6), r.get("pareto", 0) >= 0.5) for _, r in mine]
        else:  # against the preset's first configuration (full detail): its own point has no error
            raw = [(r["real_time"], max(r[key], 1e-6)) for _, r in mine]
            front = set(front_of(raw))
            points = [(t, e, (t, e) in front) for t, e in raw]
            for (n, _), (t, e) in zip(mine, raw):
                ax.annotate(n.split("/", 1)[1].split("/iterations")[0].replace("lod_pixels:", "") if "/" in n else "",
                            (t, e), fontsize=7, color=colour, xytext=(3, 3), textcoords="offset points")
        front = sorted((t, e) for t, e, on in points if on)
        others = [(t, e) for t, e, on in points if not on]
        if others:
            ax.scatter(*zip(*others), s=30, facecolors="none", edgecolors=colour, alpha=0.7)
        if front:
            ax.plot(*zip(*front), "o-", color=colour, label=f"{preset}: Pareto front")
    log_axes(ax)
    ax.set_xlabel("median GPU frame time [ms]")
    ax.set_ylabel("relative RMSE against the CPU reference" if against == "reference"
                  else "relative RMSE against full detail (each scene's first configuration; 1e-6: itself)")
    ax.set_title(device_line(doc), fontsize=9)
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], linestyle="none", marker="o", markerfacecolor="none", markeredgecolor="grey",
                          label="dominated configuration"))
    ax.legend(handles=handles, fontsize=9)
    fig.suptitle(title or "Error against frame time per configuration")
    return fig


def read_table(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader((line for line in f if not line.startswith("#")), delimiter="\t"))
        table = [{**r, **{k: float(r[k]) for k in ("slabs", "frame_ms", "cpu_prepare_ms", "rel_rmse")}} for r in rows]
    except (OSError, KeyError, TypeError, ValueError) as e:
        fail(f"cannot read {path} (tools/paper_table.sh's table.tsv): {e}")
    conventional = sorted((r for r in table if r["method"] == "conventional"), key=lambda r: r["slabs"])
    proposed = next((r for r in table if r["method"] == "proposed"), None)
    if not conventional or proposed is None:
        fail(f"{path}: needs a proposed row and conventional rows")
    return proposed, conventional


def plot_paper_table(proposed, conventional, title):
    k = [r["slabs"] for r in conventional]
    fig, (err, time) = plt.subplots(1, 2, figsize=(12, 5))
    err.plot(k, [r["rel_rmse"] for r in conventional], "o-", color="C0", label="conventional (K slabs)")
    err.axhline(proposed["rel_rmse"], color="C3", linewidth=2, label=f"proposed ({proposed['rel_rmse']:.2g})")
    err.set_ylabel("relative RMSE against the CPU reference")
    err.set_title("error")
    time.plot(k, [r["frame_ms"] / 1e3 for r in conventional], "o-", color="C0", label="conventional: frame")
    time.plot(k, [r["cpu_prepare_ms"] / 1e3 for r in conventional], "s--", color="C0", alpha=0.6,
              label="conventional: its CPU preparation")
    time.axhline(proposed["frame_ms"] / 1e3, color="C3", linewidth=2, label=f"proposed ({proposed['frame_ms'] / 1e3:.1f} s)")
    time.set_ylabel("median frame time [s]")
    time.set_title("frame time")
    for ax in (err, time):
        log_axes(ax)
        log_ticks_at(ax.xaxis, k)
        ax.set_xlabel("slabs K of the conventional method")
        ax.legend(fontsize=9)
    fig.suptitle(title or "The conventional method (K slabs) against the proposed method")
    return fig


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("kind", choices=["scaling", "pareto", "paper-table"])
    parser.add_argument("input", help="lightshafts-bench --json file (scaling, pareto) or table.tsv (paper-table)")
    parser.add_argument("output", help="the PNG to write")
    parser.add_argument("--title", help="the figure's title (default: what it shows)")
    parser.add_argument("--against", choices=["reference", "first"], default="reference",
                        help="pareto: the error against the CPU reference, or against each scene's first configuration")
    a = parser.parse_args()
    if a.kind == "paper-table":
        fig = plot_paper_table(*read_table(a.input), a.title)
    else:
        fig = plot_scaling(read_json(a.input), a.title) if a.kind == "scaling" else plot_pareto(read_json(a.input), a.title, a.against)
    fig.tight_layout()
    try:
        fig.savefig(a.output, dpi=100)
    except OSError as e:
        print(f"plot.py: cannot write {a.output}: {e}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
