"""scripts/plot sweep: a figure of a `trajopt sweep` cases.csv (called from scripts/plot).

  scripts/plot sweep CASES.csv --x KEY [--y KEY] --z KEY --out FILE.png [--title TEXT] [--dpi N]
                    [--include-infeasible]
      --x only: Z against X, a line (one line per value of every other axis that varies);
      --x and --y: a filled contour map of Z over X and Y with the case points.
      Cases that are infeasible (column `feasible` false) or did not end with status ok are
      marked and left out of the line/contour: infeasible ✕, failed or not run ○ (grey).
      --include-infeasible draws infeasible cases too (still marked), e.g. for `propagate` sweeps
      of fixed parameters, which are rarely feasible.

Exit: 0 written; 1 nothing to plot / matplotlib missing / unreadable file; 2 bad arguments
(an unknown column among --x, --y, --z is named with the columns there are).
"""
import argparse
import csv
import math
import os
import sys


class PlotError(Exception):
    pass


class UsageError(Exception):
    pass


def as_float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read_cases(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise PlotError(f"{path}: {e.strerror}")
    if not rows:
        raise PlotError(f"{path}: no cases")
    if "status" not in rows[0] or "case" not in rows[0]:
        raise PlotError(f"{path}: not a cases.csv of trajopt sweep (no case/status columns)")
    return rows


INCLUDE_INFEASIBLE = False


def usable(r):
    """A case whose Z is a result to draw: it ended ok and is feasible (when that is reported)."""
    return r.get("status") == "ok" and (INCLUDE_INFEASIBLE or r.get("feasible", "true") != "false")


def mark_points(ax, rows, xkey, ykey):
    """Infeasible and failed cases at their place (y: the row's Y, or its Z for a line plot)."""
    infeasible = [r for r in rows if r.get("status") == "ok" and r.get("feasible") == "false"]
    failed = [r for r in rows if r.get("status") != "ok"]
    for group, style, label in ((infeasible, dict(marker="x", color="red", s=60, linewidths=2), "infeasible"),
                                (failed, dict(marker="o", facecolors="none", edgecolors="grey", s=60), "failed / not run")):
        pts = [(as_float(r[xkey]), as_float(r[ykey])) for r in group]
        pts = [p for p in pts if math.isfinite(p[0]) and math.isfinite(p[1])]
        if pts:
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], label=f"{label} ({len(pts)})", zorder=5, clip_on=False, **style)


def plot_line(plt, rows, a):
    axis_cols = axis_columns(rows)
    others = [k for k in axis_cols if k != a.x and len({r[k] for r in rows}) > 1]
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in others), []).append(r)
    fig, ax = plt.subplots(figsize=(8, 5.5))
    drawn = 0
    for key, rs in sorted(groups.items(), key=lambda kv: [as_float(v) if math.isfinite(as_float(v)) else v for v in kv[0]]):
        pts = sorted((as_float(r[a.x]), as_float(r[a.z])) for r in rs if usable(r))
        pts = [p for p in pts if math.isfinite(p[0]) and math.isfinite(p[1])]
        if not pts:
            continue
        label = ", ".join(f"{k}={v}" for k, v in zip(others, key)) or None
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", markersize=4, linewidth=1.4, label=label)
        drawn += 1
    if not drawn:
        raise PlotError(f"no feasible case with a finite {a.z}")
    mark_points(ax, rows, a.x, a.z)
    ax.set_xlabel(a.x)
    ax.set_ylabel(a.z)
    ax.grid(True, alpha=0.4)
    if drawn > 1 or any(r.get("status") != "ok" or r.get("feasible") == "false" for r in rows):
        ax.legend(fontsize=8)
    return fig, ax


def plot_map(plt, rows, a):
    xs = sorted({as_float(r[a.x]) for r in rows if math.isfinite(as_float(r[a.x]))})
    ys = sorted({as_float(r[a.y]) for r in rows if math.isfinite(as_float(r[a.y]))})
    if len(xs) < 2 or len(ys) < 2:
        raise PlotError(f"a map needs at least two values of {a.x} and of {a.y}")
    z = [[math.nan] * len(xs) for _ in ys]
    seen = {}
    for r in rows:
        x, y = as_float(r[a.x]), as_float(r[a.y])
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        if (x, y) in seen:
            raise PlotError(f"cases {seen[(x, y)]} and {r['case']} share {a.x}={x:g}, {a.y}={y:g}: "
                            "another axis varies too (plot a subset)")
        seen[(x, y)] = r["case"]
        if usable(r):
            z[ys.index(y)][xs.index(x)] = as_float(r[a.z])
    finite = [v for row in z for v in row if math.isfinite(v)]
    if not finite:
        raise PlotError(f"no feasible case with a finite {a.z}")
    import numpy as np
    Z = np.ma.masked_invalid(np.array(z))
    fig, ax = plt.subplots(figsize=(8.5, 6))
    levels = np.linspace(min(finite), max(finite), 15) if max(finite) > min(finite) else None
    cs = ax.contourf(xs, ys, Z, levels=levels, cmap="viridis")
    if levels is not None:
        lines = ax.contour(xs, ys, Z, levels=levels[::2], colors="white", linewidths=0.6, alpha=0.7)
        ax.clabel(lines, fmt="%.4g", fontsize=7)
    fig.colorbar(cs, ax=ax, label=a.z)
    ok = [(as_float(r[a.x]), as_float(r[a.y])) for r in rows if usable(r)]
    ax.scatter([p[0] for p in ok], [p[1] for p in ok], s=6, color="black", alpha=0.5, label=f"cases ({len(ok)})", clip_on=False)
    mark_points(ax, rows, a.x, a.y)
    ax.set_xlabel(a.x)
    ax.set_ylabel(a.y)
    ax.legend(fontsize=8, loc="best")
    return fig, ax


def axis_columns(rows):
    """The axis columns of cases.csv: between `dir` and `status`."""
    cols = list(rows[0].keys())
    return cols[cols.index("dir") + 1:cols.index("status")] if "dir" in cols else []


def main(argv, save, import_pyplot):
    p = argparse.ArgumentParser(prog="scripts/plot sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("csv")
    p.add_argument("--x", required=True)
    p.add_argument("--y", default="")
    p.add_argument("--z", required=True)
    p.add_argument("--out", required=True, help="output PNG")
    p.add_argument("--title", default="")
    p.add_argument("--dpi", type=int, default=100)
    p.add_argument("--include-infeasible", action="store_true")
    a = p.parse_args(argv)  # usage errors: exit 2
    global INCLUDE_INFEASIBLE
    INCLUDE_INFEASIBLE = a.include_infeasible
    try:
        rows = read_cases(a.csv)
        for k in filter(None, (a.x, a.y, a.z)):
            if k not in rows[0]:
                raise UsageError(f"{a.csv}: no column '{k}' (columns: {', '.join(rows[0].keys())})")
        plt = import_pyplot()
        fig, ax = plot_map(plt, rows, a) if a.y else plot_line(plt, rows, a)
        feasible = sum(r.get("status") == "ok" and r.get("feasible", "true") != "false" for r in rows)
        ax.set_title(a.title or f"{os.path.basename(os.path.dirname(os.path.abspath(a.csv)))}: "
                                f"{a.z} ({feasible} of {len(rows)} cases feasible)", fontsize=11)
        save(fig, a.out, a.dpi)
    except UsageError as e:
        print(f"scripts/plot sweep: {e}", file=sys.stderr)
        return 2
    except PlotError as e:
        print(f"scripts/plot sweep: {e}", file=sys.stderr)
        return 1
    return 0
