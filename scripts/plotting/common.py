"""Shared pieces of scripts/plot: errors and exit codes, CSV reading, the subcommand record,
saving figures, and the --dump of what a figure shows."""
import csv
import math
import os
import sys

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


class PlotError(Exception):
    """The environment failed (matplotlib missing, output not writable): exit 1."""
    exit_code = EXIT_FAILED


class InputError(PlotError):
    """Invalid input (unreadable file, not the expected table, nothing plottable): exit 2.
    The message names the file."""
    exit_code = EXIT_INPUT


class Command:
    """One subcommand of scripts/plot: its name, one-line help, a function that adds its
    arguments to an argparse parser, and the function that runs it on the parsed arguments.
    `png` commands also get --out, --title, --dpi and --dump."""

    def __init__(self, name, help, configure, run, png=True):
        self.name, self.help, self.configure, self.run, self.png = name, help, configure, run, png


def import_pyplot():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise PlotError(f"matplotlib is not available ({e}); install python3-matplotlib (scripts/setup)")
    return plt


def as_float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read_csv(path):
    """Rows of a CSV file with a header as dicts; InputError naming the file when it cannot be
    read, is empty or has no data rows."""
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            rows = list(reader)
            header = reader.fieldnames
    except OSError as e:
        raise InputError(f"{path}: {e.strerror}")
    except (UnicodeDecodeError, csv.Error) as e:
        raise InputError(f"{path}: not a CSV file ({e})")
    if not header:
        raise InputError(f"{path}: empty file")
    if not rows:
        raise InputError(f"{path}: header only, no data rows")
    return rows


def require_columns(path, rows, need, what):
    missing = [c for c in need if c not in rows[0]]
    if missing:
        raise InputError(f"{path}: not {what} (missing columns: {', '.join(missing)})")


def read_key_values(path):
    """summary.csv (key,value) as a dict; {} when the file does not exist."""
    if not os.path.exists(path):
        return {}
    try:
        with open(path, newline="") as f:
            return {r[0]: r[1] for r in csv.reader(f) if len(r) >= 2}
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError(f"{path}: unreadable ({e})")


def dump_figure(fig, path):
    """Writes every line the figure draws as CSV rows panel,series,x_label,y_label,x,y (panel:
    the axes title; series: the line's gid or label): what a person sees, for tests."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["panel", "series", "x_label", "y_label", "x", "y"])
        for ax in fig.axes:
            for line in ax.get_lines():
                series = line.get_gid() or line.get_label()
                for x, y in zip(line.get_xdata(), line.get_ydata()):
                    w.writerow([ax.get_title(), series, ax.get_xlabel(), ax.get_ylabel(), repr(float(x)), repr(float(y))])


def save(fig, args):
    """Writes the PNG atomically (and the --dump CSV); prints the PNG's path."""
    out = args.out
    if os.path.isdir(out):
        raise InputError(f"--out {out}: a folder, not a PNG file name")
    tmp = out + ".tmp.png"
    try:
        os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
        fig.savefig(tmp, dpi=args.dpi)
        os.replace(tmp, out)
    except OSError as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise PlotError(f"{out}: cannot write ({e.strerror})")
    if args.dump:
        dump_figure(fig, args.dump)
    print(out)


def warn(message):
    print(f"scripts/plot: {message}", file=sys.stderr)
