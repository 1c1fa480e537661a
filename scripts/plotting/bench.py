"""scripts/plot's bench subcommands: work-precision, steps, table, equal-accuracy. They read
`trajopt bench` cpu_times.csv files and the merged CSVs of scripts/sweep-* (a `scenario` column
first)."""
import math
import os

from .common import Command, InputError, as_float, import_pyplot, read_csv, read_key_values, require_columns, save

METHOD_LABELS = {"rk4": "RK4", "rkf45": "RKF4(5)", "rkf78": "RKF7(8)", "dopri87": "DOPRI8(7)", "tsi": "TSI"}
METHOD_ORDER = ["rk4", "rkf45", "rkf78", "dopri87", "tsi"]
NEED = ["integrator", "order", "tolerance", "step_s", "cpu_s_median", "cpu_s_min", "steps", "rhs_evaluations",
        "position_error_m", "mass_error_kg"]


class Mode:
    """What the columns of a cpu_times table mean: `trajopt bench` times propagations (mode
    propagate) or whole optimisations (--mode run: steps = propagations, the errors compare the
    optima, GLOM by mass_error_kg; its summary.csv says so)."""

    def __init__(self, name, error_column, error_label, cpu_label, cpu_unit, steps_label):
        self.name, self.error_column, self.error_label = name, error_column, error_label
        self.cpu_label, self.cpu_unit, self.steps_label = cpu_label, cpu_unit, steps_label
        self.cpu_scale = {"ms": 1e3, "s": 1.0}[cpu_unit]


PROPAGATE = Mode("propagate", "position_error_m", "final position error vs reference [m]",
                 "CPU time per propagation", "ms", "accepted steps per propagation")
RUN = Mode("run", "mass_error_kg", "|GLOM − reference optimum's GLOM| [kg]",
           "process CPU time per optimisation", "s", "propagations per optimisation")


def table_mode(path, rows):
    """The Mode of one file: summary.csv beside it (`mode`) when there is one, else from the
    counts — a propagation takes at least one RHS evaluation per step, an optimisation has far
    fewer local solves (rhs_evaluations in run mode) than propagations (steps)."""
    kv = read_key_values(os.path.join(os.path.dirname(os.path.abspath(path)), "summary.csv"))
    if kv.get("command") == "bench" and kv.get("mode") in ("propagate", "run"):
        return RUN if kv["mode"] == "run" else PROPAGATE
    counted = [r for r in rows if as_float(r["steps"]) > 0 and as_float(r["rhs_evaluations"]) >= 0]
    if counted and all(as_float(r["rhs_evaluations"]) < as_float(r["steps"]) for r in counted):
        return RUN
    return PROPAGATE


def parse_order(path, line, r):
    """TSI order: an integer, or "auto" (the order from the tolerance); None for RK rows."""
    text = (r.get("order") or "").strip().lower()
    if r["integrator"].strip().lower() != "tsi":
        return None
    if text == "auto":
        return "auto"
    try:
        return int(text)
    except ValueError:
        raise InputError(f"{path}:{line}: order '{r.get('order')}' is neither an integer nor auto")


def read_bench(paths):
    """(rows, mode) of cpu_times.csv / merged sweep CSVs: rows as dicts with typed fields. Every
    file must be of the same Mode."""
    out, modes = [], {}
    for p in paths:
        rows = read_csv(p)
        require_columns(p, rows, NEED, "a cpu_times table of trajopt bench")
        modes[p] = table_mode(p, rows)
        default_scenario = os.path.basename(os.path.dirname(os.path.abspath(p))) if len(paths) > 1 else ""
        for i, r in enumerate(rows):
            out.append({
                "scenario": r.get("scenario") or default_scenario,
                "integrator": r["integrator"].strip().lower(),
                "order": parse_order(p, i + 2, r),
                "tolerance": as_float(r["tolerance"]),
                "step_s": as_float(r["step_s"]),
                "cpu_s_median": as_float(r["cpu_s_median"]),
                "cpu_s_min": as_float(r["cpu_s_min"]),
                "steps": as_float(r["steps"]),
                "position_error_m": as_float(r["position_error_m"]),
                "mass_error_kg": as_float(r["mass_error_kg"]),
            })
    if len({m.name for m in modes.values()}) > 1:
        listing = "; ".join(f"{p}: {m.name}" for p, m in modes.items())
        raise InputError(f"the files mix `trajopt bench` modes ({listing}); plot each mode on its own")
    return out, next(iter(modes.values()))


def series_key(r):
    m = r["integrator"]
    rank = METHOD_ORDER.index(m) if m in METHOD_ORDER else len(METHOD_ORDER)
    order = r["order"] if m == "tsi" else None
    # integer orders ascending, then auto
    return (rank, m, (1, 0) if order == "auto" else (0, order or 0))


def series_label(key):
    _, m, (is_auto, order) = key
    name = METHOD_LABELS.get(m, m)
    if m != "tsi":
        return name
    return f"{name} auto order" if is_auto else f"{name} order {order}"


def setting_text(r):
    """A row's TSI order as the table columns print it."""
    return "auto order" if r["order"] == "auto" else f"order {r['order']}"


def group(rows, predicate):
    """{scenario: {series_key: [rows]}} of the rows that satisfy predicate."""
    g = {}
    for r in rows:
        if predicate(r):
            g.setdefault(r["scenario"], {}).setdefault(series_key(r), []).append(r)
    return g


def styles(keys):
    """Distinct colour/marker per series: RK methods in warm/grey colours, TSI orders in blues
    and greens, the auto order black."""
    rk_colours = {"rk4": "#7f7f7f", "rkf45": "#d62728", "rkf78": "#ff7f0e", "dopri87": "#8c564b"}
    tsi = [k for k in keys if k[1] == "tsi" and not k[2][0]]
    import matplotlib
    cmap = matplotlib.colormaps["viridis"] if hasattr(matplotlib, "colormaps") else matplotlib.cm.get_cmap("viridis")
    markers = "os^Dv<>phX*"
    st = {}
    for k in keys:
        if k[1] == "tsi" and k[2][0]:
            st[k] = dict(color="black", marker="*", linestyle="-.")
        elif k[1] == "tsi":
            j = tsi.index(k)
            st[k] = dict(color=cmap(0.1 + 0.75 * j / max(1, len(tsi) - 1)), marker=markers[j % len(markers)],
                         linestyle="-")
        else:
            st[k] = dict(color=rk_colours.get(k[1], "black"), marker="s", linestyle="--")
    return st


def panels(plt, n, title):
    cols = min(n, 2)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(7.5 * cols, 5.6 * rows), squeeze=False)
    if title:
        fig.suptitle(title, fontsize=13)
    flat = [a for row in axes for a in row]
    for a in flat[n:]:
        a.set_visible(False)
    return fig, flat[:n]


def log_axis_ticks(axis):
    """Labels 1, 2, 5 × 10^k (more digits on shorter spans) on a log axis that spans less than
    about two decades: matplotlib labels only the powers of ten, which leaves such an axis with
    one label or none."""
    import matplotlib.ticker as mt
    lo, hi = sorted(axis.get_view_interval())
    if lo <= 0 or hi / lo > 150:
        return
    ratio = hi / lo
    subs = (1.0, 2.0, 5.0) if ratio > 30 else (1.0, 2.0, 3.0, 5.0) if ratio > 4 else tuple(float(d) for d in range(1, 10))
    axis.set_major_locator(mt.LogLocator(base=10, subs=subs))
    axis.set_major_formatter(mt.FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(mt.NullFormatter())


def tol_text(r):
    if r["integrator"] == "rk4":
        return f"h={r['step_s']:g}"
    e = math.log10(r["tolerance"]) if r["tolerance"] > 0 else math.nan
    return f"{e:.0f}" if abs(e - round(e)) < 1e-9 else f"{r['tolerance']:.0e}"


def cpu_column(args):
    return "cpu_s_median" if args.cpu == "median" else "cpu_s_min"


def finish_panel(ax, title):
    ax.set_title(title, fontsize=11)
    ax.grid(True, which="major", alpha=0.5)
    ax.grid(True, which="minor", alpha=0.15)


def finish_figure(fig, axes, g, args, annotate=False):
    """One legend for all panels, below them (a legend inside a panel hides points), in method
    order, then save."""
    order = [series_label(k) for k in sorted({k for series in g.values() for k in series})]
    found = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            found.setdefault(lab, h)
    labels = [lab for lab in order if lab in found]
    handles = [found[lab] for lab in labels]
    ncol = min(len(labels), 6)
    legend_rows = (len(labels) + ncol - 1) // ncol
    height = fig.get_figheight()
    bottom = (0.35 + 0.22 * legend_rows) / height
    fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=9, frameon=False,
               title="method" + ("; point labels: log10 tolerance (RK4: step h)" if annotate else ""),
               title_fontsize=9)
    fig.tight_layout(rect=(0, bottom, 1, 1))
    save(fig, args)


def draw_series(plt, args, g, xy, annotate=False):
    """One panel per scenario of g, one log-log line per series through xy(row) = (x, y), points
    in x order; annotate: each point labelled with its tolerance. Returns (fig, [(ax, scenario)])."""
    fig, axes = panels(plt, len(g), args.title)
    for ax, (scenario, series) in zip(axes, sorted(g.items())):
        keys = sorted(series)
        st = styles(keys)
        for k in keys:
            pts = sorted(((xy(r), r) for r in series[k]), key=lambda p: p[0])
            ax.loglog([x for (x, _), _ in pts], [y for (_, y), _ in pts], label=series_label(k), markersize=5,
                      linewidth=1.4, **st[k])
            for (x, y), r in pts if annotate else []:
                ax.annotate(tol_text(r), (x, y), textcoords="offset points", xytext=(4, 3), fontsize=6.5,
                            color=st[k]["color"])
    return fig, list(zip(axes, sorted(g)))


def plot_work_precision(args):
    cpu = cpu_column(args)
    rows, mode = read_bench(args.csv)
    err = mode.error_column
    ok = lambda r: r[err] > 0 and math.isfinite(r[err]) and r[cpu] > 0
    g = group(rows, ok)
    if not g:
        raise InputError(f"{', '.join(args.csv)}: no rows with a finite, positive {err} and CPU time")
    fig, drawn = draw_series(import_pyplot(), args, g, lambda r: (r[err], mode.cpu_scale * r[cpu]), args.annotate)
    for ax, scenario in drawn:
        ax.set_xlabel(mode.error_label)
        ax.set_ylabel(f"{mode.cpu_label} ({args.cpu}) [{mode.cpu_unit}]")
        log_axis_ticks(ax.xaxis)
        log_axis_ticks(ax.yaxis)
        hidden = sum(1 for r in rows if r["scenario"] == scenario and not ok(r))
        title = scenario or "work-precision"
        if mode is RUN:
            title += " — `trajopt bench --mode run`: whole optimisations"
        if hidden:
            title += f"\n({hidden} setting{'s' if hidden > 1 else ''} with no positive finite error not shown)"
        finish_panel(ax, title)
    finish_figure(fig, [ax for ax, _ in drawn], g, args, args.annotate)


def plot_steps(args):
    rows, mode = read_bench(args.csv)
    ok = lambda r: r["integrator"] != "rk4" and r["tolerance"] > 0 and r["steps"] > 0
    g = group(rows, ok)
    if not g:
        raise InputError(f"{', '.join(args.csv)}: no adaptive rows (tolerance > 0, steps > 0)")
    fig, drawn = draw_series(import_pyplot(), args, g, lambda r: (r["tolerance"], r["steps"]))
    for ax, scenario in drawn:
        ax.set_xlabel("tolerance (relative)")
        ax.set_ylabel(mode.steps_label)
        log_axis_ticks(ax.yaxis)
        finish_panel(ax, (scenario or "steps vs tolerance") +
                     (" — `trajopt bench --mode run`" if mode is RUN else ""))
    finish_figure(fig, [ax for ax, _ in drawn], g, args)


def parse_list(option, text, kind):
    try:
        return [kind(t) for t in text.split(",")] if text else []
    except ValueError:
        raise InputError(f"{option}: bad list '{text}'")


def propagation_rows(paths, command):
    """Rows of propagate-mode tables; a `bench --mode run` table is invalid input for the
    Markdown tables, which compare final position errors of propagations."""
    rows, mode = read_bench(paths)
    if mode is RUN:
        raise InputError(f"{', '.join(paths)}: a `trajopt bench --mode run` table (whole optimisations); "
                         f"`{command}` compares propagations — use work-precision or steps for it")
    return rows


def print_table(args):
    cpu = cpu_column(args)
    tols = parse_list("--tolerances", args.tolerances, float)
    orders = parse_list("--orders", args.orders, lambda t: "auto" if t.strip() == "auto" else int(t))
    rows = propagation_rows(args.csv, "table")
    g = group(rows, lambda r: r["integrator"] != "rk4" and r["tolerance"] > 0)
    if not g:
        raise InputError(f"{', '.join(args.csv)}: no adaptive rows")
    print(f"| scenario | tolerance | method | CPU time ({args.cpu}) [ms] | × fastest | steps | position error [m] |")
    print("|---|---|---|---:|---:|---:|---:|")
    for scenario, series in sorted(g.items()):
        for tol in tols:
            picked = []
            for k in sorted(series):
                if k[1] == "tsi" and orders and ("auto" if k[2][0] else k[2][1]) not in orders:
                    continue
                for r in series[k]:
                    if abs(r["tolerance"] - tol) <= 1e-9 * tol:
                        picked.append((k, r))
            if not picked:
                continue
            fastest = min(r[cpu] for _, r in picked)
            for k, r in picked:
                print(f"| {scenario} | {tol:.0e} | {series_label(k)} | {1e3 * r[cpu]:.3f} | {r[cpu] / fastest:.1f} | "
                      f"{r['steps']:.0f} | {r['position_error_m']:.1e} |")


def print_equal_accuracy(args):
    cpu = cpu_column(args)
    tols = parse_list("--tolerances", args.tolerances, float)
    rows = [r for r in propagation_rows(args.csv, "equal-accuracy")
            if not math.isnan(r["position_error_m"]) and not math.isnan(r[cpu]) and r["tolerance"] > 0]
    printed = False
    for scenario in sorted({r["scenario"] for r in rows}):
        here = [r for r in rows if r["scenario"] == scenario]
        tsi = [r for r in here if r["integrator"] == "tsi"]
        for m in ("rkf45", "rkf78", "dopri87"):
            for tol in tols:
                rk = [r for r in here if r["integrator"] == m and abs(r["tolerance"] - tol) <= 1e-9 * tol]
                if not rk:
                    continue
                if not printed:
                    print(f"| scenario | method | tolerance | CPU ({args.cpu}) [ms] | position error [m] | "
                          f"cheapest TSI as accurate | TSI CPU [ms] | TSI error [m] | speed-up RK/TSI |")
                    print("|---|---|---|---:|---:|---|---:|---:|---:|")
                    printed = True
                r = rk[0]
                ok = [t for t in tsi if t["position_error_m"] <= r["position_error_m"]]
                if not ok:
                    print(f"| {scenario} | {METHOD_LABELS[m]} | {tol:.0e} | {1e3 * r[cpu]:.3f} | "
                          f"{r['position_error_m']:.1e} | none | | | none |")
                    continue
                t = min(ok, key=lambda x: x[cpu])
                print(f"| {scenario} | {METHOD_LABELS[m]} | {tol:.0e} | {1e3 * r[cpu]:.3f} | "
                      f"{r['position_error_m']:.1e} | {setting_text(t)}, {t['tolerance']:.0e} | {1e3 * t[cpu]:.3f} | "
                      f"{t['position_error_m']:.1e} | {r[cpu] / t[cpu]:.2f} |")
    if not printed:
        raise InputError(f"{', '.join(args.csv)}: no RK rows at the listed tolerances")


def configure_work_precision(p):
    p.add_argument("csv", nargs="+")
    p.add_argument("--cpu", choices=["median", "min"], default="median")
    p.add_argument("--no-annotate", dest="annotate", action="store_false", help="no tolerance labels at points")


def configure_steps(p):
    p.add_argument("csv", nargs="+")


def configure_table(p):
    p.add_argument("csv", nargs="+")
    p.add_argument("--tolerances", default="1e-8,1e-10,1e-12")
    p.add_argument("--orders", default="", help="TSI orders to list, integers or auto (default all)")
    p.add_argument("--cpu", choices=["median", "min"], default="median")


def configure_equal_accuracy(p):
    p.add_argument("csv", nargs="+")
    p.add_argument("--tolerances", default="1e-10,1e-13")
    p.add_argument("--cpu", choices=["median", "min"], default="median")


WORK_PRECISION = Command("work-precision", "CPU time vs final error, log-log", configure_work_precision,
                         plot_work_precision)
STEPS = Command("steps", "accepted steps vs tolerance", configure_steps, plot_steps)
TABLE = Command("table", "Markdown table of CPU time and error per tolerance (stdout)", configure_table, print_table,
                png=False)
EQUAL_ACCURACY = Command("equal-accuracy", "TSI speed-up over each RK method at equal accuracy (stdout)",
                         configure_equal_accuracy, print_equal_accuracy, png=False)
