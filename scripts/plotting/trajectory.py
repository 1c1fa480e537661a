"""scripts/plot trajectory: one figure of a `trajopt run`/`propagate` trajectory.csv, its panels
chosen from what the trajectory is:

  * a flight through the atmosphere (dynamic pressure ≥ 1 Pa somewhere: an ascent, V1, V2):
    altitude, speed and mass over the whole flight; altitude, Mach and dynamic pressure over
    the atmospheric part when that is a small part of the flight (an ascent zoom); the ground
    track;
  * a flight over a plane (no central sphere: the falling body): altitude, vertical velocity,
    speed, mass when it changes;
  * an orbit (Kepler, low thrust): distance, speed, semi-major axis, eccentricity, inclination,
    and mass when it changes; a quantity that stays constant to 1e-6 is drawn as its drift from
    the initial value; μ from the body (by its radius) unless an unpowered stretch contradicts
    it, or --mu; the ground track about a rotating body, else the orbit in the x–y plane.

A run folder that also holds the collocation refinement (refined_trajectory.csv and
refined_controls.csv of optimiser.refine: collocation or `trajopt refine`) gets instead the two
solutions together: altitude, speed, pitch and mass of the parametrised and the refined ascent
(pitch: the refined thrust elevation above the local horizontal; trajectory.csv has no thrust
direction, so for the parametrised solution its flight-path angle is drawn — the thrust
direction of a gravity turn, not of other laws — with the refined flight-path angle beside it).

Guidance phases are coloured bands in every time panel, named in the legend at the top. The
ground track is broken where it crosses the ±180° meridian (split_track) and drawn with equal
degrees on both axes over a latitude/longitude graticule (no coastlines)."""
import math
import os

from .common import Command, InputError, as_float, import_pyplot, read_csv, read_key_values, require_columns, save

NEED = ["t_s", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "mass_kg", "altitude_m", "latitude_deg",
        "longitude_deg", "ground_speed_mps", "mach", "dynamic_pressure_pa", "thrust_n", "phase"]
OPTIONAL = ["flight_path_angle_deg"]

# Central bodies by reference radius (|r| − altitude): name and μ for the orbital elements.
# Values of configs/mars.yaml and scenarios/verification/lowthrust_*.yaml; --mu overrides.
BODIES = [("Mars", 3396.0e3, 4.2828314e13), ("Sun", 6.957e8, 1.32712440018e20)]
AU_M = 1.495978707e11
PHASE_COLOURS = ["#c6dbef", "#fdd0a2", "#c7e9c0", "#dadaeb", "#fcbba1", "#fee391", "#c7eae5", "#f2c6e0"]
COAST_COLOUR = "#e3e3e3"
ATMOSPHERE_Q_PA = 1.0


def split_track(lon, lat):
    """Segments [(lons, lats), ...] of a ground track in degrees, longitudes in [-180, 180]:
    where consecutive points are more than 180° of longitude apart the track crosses the ±180°
    meridian, so the segment ends on that edge and the next starts on the opposite edge, at the
    latitude interpolated linearly in the unwrapped longitude."""
    if not lon:
        return []
    segs = [([lon[0]], [lat[0]])]
    for i in range(1, len(lon)):
        a, b = lon[i - 1], lon[i]
        if b - a > 180.0:  # westward across -180°
            b_unwrapped, edge = b - 360.0, -180.0
        elif b - a < -180.0:  # eastward across +180°
            b_unwrapped, edge = b + 360.0, 180.0
        else:
            segs[-1][0].append(b)
            segs[-1][1].append(lat[i])
            continue
        f = (edge - a) / (b_unwrapped - a)
        lat_edge = lat[i - 1] + f * (lat[i] - lat[i - 1])
        segs[-1][0].append(edge)
        segs[-1][1].append(lat_edge)
        segs.append(([-edge, b], [lat_edge, lat[i]]))
    return segs


class Trajectory:
    """The columns of one trajectory.csv as floats (phase as text), with what follows from them."""

    def __init__(self, path, mu=None):
        rows = read_csv(path)
        require_columns(path, rows, NEED, "a trajectory.csv of trajopt run/propagate")
        self.path = path
        self.c = {k: [as_float(r[k]) for r in rows] for k in NEED + OPTIONAL if k != "phase" and k in rows[0]}
        self.phase = [r["phase"] for r in rows]
        for k in ("t_s", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "altitude_m"):
            bad = next((i for i, v in enumerate(self.c[k]) if not math.isfinite(v)), None)
            if bad is not None:
                raise InputError(f"{path}:{bad + 2}: {k} is not a finite number ('{rows[bad][k]}')")
        self.t = self.c["t_s"]
        if any(b < a for a, b in zip(self.t, self.t[1:])):
            raise InputError(f"{path}: t_s decreases")
        self.r = [math.sqrt(x * x + y * y + z * z) for x, y, z in zip(self.c["x_m"], self.c["y_m"], self.c["z_m"])]
        self.v = [math.sqrt(x * x + y * y + z * z) for x, y, z in
                  zip(self.c["vx_mps"], self.c["vy_mps"], self.c["vz_mps"])]
        radius = sorted(r - h for r, h in zip(self.r, self.c["altitude_m"]))[len(self.r) // 2]
        self.body, self.mu = "central body", mu
        for name, rb, mub in BODIES:
            if abs(radius - rb) <= 1e-6 * rb:
                self.body = name
                self.mu = mu if mu else mub
        self.radius_m = radius
        self.mu_note = ""
        if self.mu and not mu:
            self.check_mu(rows)
        q = [v for v in self.c["dynamic_pressure_pa"] if math.isfinite(v)]
        self.atmospheric = bool(q) and max(q) >= ATMOSPHERE_Q_PA
        self.flat = abs(radius) < 1.0  # no central sphere: altitude is z over a plane (falling body)
        alt = self.c["altitude_m"]
        self.from_pad = self.c["ground_speed_mps"][0] < 1.0 and alt[0] < 10e3 and max(alt) > alt[0] + 100.0
        # The body rotates when the longitude drifts against the inertial one, atan2(y, x).
        drift = [math.remainder(math.degrees(math.atan2(y, x)) - lon, 360.0)
                 for x, y, lon in zip(self.c["x_m"], self.c["y_m"], self.c["longitude_deg"])]
        self.rotating = max(abs(math.remainder(d - drift[0], 360.0)) for d in drift) > 1e-6

    def check_mu(self, rows):
        """Drops the body's μ when an unpowered stretch of the trajectory contradicts it: there
        v²/2 − μ/r is constant (up to J2-sized terms), so the rows of least and greatest r give
        μ = Δ(v²/2) / Δ(1/r). Guards against a scenario that changed the body's μ."""
        drag = [as_float(r.get("drag_n", "0")) for r in rows]
        coast = [i for i, (f, d) in enumerate(zip(self.c["thrust_n"], drag)) if f == 0 and d == 0]
        if len(coast) < 2:
            return
        a, b = min(coast, key=lambda i: self.r[i]), max(coast, key=lambda i: self.r[i])
        if self.r[b] < self.r[a] * (1 + 1e-4):
            return
        mu = (self.v[a] ** 2 - self.v[b] ** 2) / 2 / (1 / self.r[a] - 1 / self.r[b])
        if abs(mu / self.mu - 1) > 1e-2:
            self.mu_note = (f"{self.body}'s μ = {self.mu:g} m³/s² contradicts the trajectory's energy "
                            f"(μ ≈ {mu:.6g}); give --mu")
            self.mu = None

    def phases(self):
        """[(name, t_begin, t_end)] of the guidance phases in order."""
        out = []
        for i, p in enumerate(self.phase):
            if not out or out[-1][0] != p:
                if out:
                    out[-1][2] = self.t[i]
                out.append([p, self.t[i], self.t[i]])
        if out:
            out[-1][2] = self.t[-1]
        return [tuple(p) for p in out if p[2] > p[1]]

    def elements(self):
        """{a_m, e, i_deg} per row from the Cartesian state; a and e need μ (None without it)."""
        out = {"a_m": [], "e": [], "i_deg": []}
        for x, y, z, vx, vy, vz, r, v in zip(self.c["x_m"], self.c["y_m"], self.c["z_m"], self.c["vx_mps"],
                                             self.c["vy_mps"], self.c["vz_mps"], self.r, self.v):
            hx, hy, hz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
            h = math.sqrt(hx * hx + hy * hy + hz * hz)
            out["i_deg"].append(math.degrees(math.acos(max(-1.0, min(1.0, hz / h)))) if h > 0 else math.nan)
            if self.mu:
                energy = 0.5 * v * v - self.mu / r
                out["a_m"].append(-self.mu / (2 * energy) if energy < 0 else math.nan)
                rv = x * vx + y * vy + z * vz
                k = v * v - self.mu / r
                ex, ey, ez = ((k * x - rv * vx) / self.mu, (k * y - rv * vy) / self.mu, (k * z - rv * vz) / self.mu)
                out["e"].append(math.sqrt(ex * ex + ey * ey + ez * ez))
        if not self.mu:
            out["a_m"] = out["e"] = None
        return out


def time_unit(span_s, ascent):
    """(divisor, unit) for the time axis: seconds for ascents, else the unit that keeps the
    numbers readable."""
    if ascent or span_s <= 3000:
        return 1.0, "s"
    for div, unit, limit in ((60.0, "min", 3 * 3600.0), (3600.0, "h", 3 * 86400.0), (86400.0, "days", 2 * 3.15576e7)):
        if span_s <= limit:
            return div, unit
    return 3.15576e7, "years"


def nice_ceil(x):
    """The smallest of 1, 2, 2.5, 5 × 10^k that is ≥ x."""
    p = 10 ** math.floor(math.log10(x))
    return next(m * p for m in (1, 2, 2.5, 5, 10) if m * p >= x * (1 - 1e-12))


class Figure:
    """Time panels share the time unit, the phase bands and their legend."""

    def __init__(self, plt, tr, title):
        self.plt, self.tr = plt, tr
        self.div, unit = time_unit(tr.t[-1] - tr.t[0], tr.atmospheric or tr.from_pad)
        self.time_label = f"time since lift-off [{unit}]" if tr.from_pad else f"time [{unit}]"
        self.tt = [t / self.div for t in tr.t]
        self.phases = tr.phases()
        self.colour = {}
        for name, _, _ in self.phases:
            if name not in self.colour:
                n = len([c for c in self.colour.values() if c != COAST_COLOUR])
                self.colour[name] = COAST_COLOUR if name == "coast" else PHASE_COLOURS[n % len(PHASE_COLOURS)]
        self.title = title

    def time_panel(self, ax, curves, ylabel, title, window=None):
        """curves: [(values, label)]; window: (t0, t1) in seconds to zoom into."""
        if len(self.phases) > 1:
            for name, t0, t1 in self.phases:
                ax.axvspan(t0 / self.div, t1 / self.div, color=self.colour[name], alpha=0.7, linewidth=0, zorder=0)
        lo, hi = math.inf, -math.inf
        for y, label in curves:
            ax.plot(self.tt, y, label=label, linewidth=1.5, zorder=2)
            for t, v in zip(self.tr.t, y):
                if math.isfinite(v) and (window is None or window[0] <= t <= window[1]):
                    lo, hi = min(lo, v), max(hi, v)
        if window:
            ax.set_xlim(window[0] / self.div, window[1] / self.div)
            if lo < hi:
                pad = 0.05 * (hi - lo)
                ax.set_ylim(lo - pad, hi + pad)
        elif self.tt[-1] > self.tt[0]:
            ax.set_xlim(self.tt[0], self.tt[-1])
        ax.set_xlabel(self.time_label)
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        ax.grid(True, alpha=0.4, zorder=1)
        if len(curves) > 1:
            ax.legend(fontsize=8.5, loc="best")
        if lo < 0 < hi:
            ax.axhline(0.0, color="black", linewidth=0.8, zorder=1)

    def phase_legend(self, fig, top):
        if len(self.phases) <= 1:
            return
        from matplotlib.patches import Patch
        handles = [Patch(facecolor=c, edgecolor="grey", linewidth=0.5, label=n) for n, c in self.colour.items()]
        fig.legend(handles=handles, loc="upper center", ncol=len(handles), fontsize=9, frameon=False,
                   bbox_to_anchor=(0.5, top), title="guidance phase (background of the time panels)",
                   title_fontsize=9)


def degree_formatter(axis, kind):
    import matplotlib.ticker as mt

    def fmt(v, _):
        v = round(v, 6)
        if v == 0 or (kind == "lon" and abs(v) == 180):
            return f"{abs(v):g}°"
        hemi = ("E" if v > 0 else "W") if kind == "lon" else ("N" if v > 0 else "S")
        return f"{abs(v):g}°{hemi}"
    axis.set_major_formatter(mt.FuncFormatter(fmt))


def ground_track(ax, tr):
    """Ground track on a latitude/longitude graticule, equal degrees on both axes; the whole
    globe when the track spans more than 120° of longitude, else its neighbourhood."""
    import matplotlib.ticker as mt
    lon, lat = tr.c["longitude_deg"], tr.c["latitude_deg"]
    segs = split_track(lon, lat)
    for k, (x, y) in enumerate(segs):
        line, = ax.plot(x, y, color="C0", linewidth=1.6, label="ground track" if k == 0 else None)
        line.set_gid(f"segment {k + 1}")
    ax.plot(lon[0], lat[0], "o", color="green", label="start", zorder=3)
    ax.plot(lon[-1], lat[-1], "s", color="red", label="end", zorder=3)
    span = max(max(x) for x, _ in segs) - min(min(x) for x, _ in segs)
    if len(segs) > 1 or span > 120:
        ax.set_xlim(-180, 180)
        ax.set_ylim(-90, 90)
        step = 30
    else:
        x0, x1, y0, y1 = min(lon), max(lon), min(lat), max(lat)
        size = max(x1 - x0, y1 - y0, 0.3)
        step = nice_ceil(size / 5)
        m = 0.12 * size
        ax.set_xlim(max(-180, math.floor((x0 - m) / step) * step), min(180, math.ceil((x1 + m) / step) * step))
        ax.set_ylim(max(-90, math.floor((y0 - m) / step) * step), min(90, math.ceil((y1 + m) / step) * step))
    ax.xaxis.set_major_locator(mt.MultipleLocator(step))
    ax.yaxis.set_major_locator(mt.MultipleLocator(step))
    degree_formatter(ax.xaxis, "lon")
    degree_formatter(ax.yaxis, "lat")
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, color="grey", alpha=0.5, linewidth=0.6)
    ax.set_xlabel(f"longitude ({tr.body}-fixed, east positive)")
    ax.set_ylabel("planetocentric latitude" if tr.body != "central body" else "latitude")
    ax.set_title(f"ground track on {tr.body}" + (" (broken at ±180°)" if len(segs) > 1 else ""), fontsize=10)
    ax.legend(fontsize=8.5, loc="best")


def orbit_plane_axes(tr):
    """(p, q, names): the x–y axes of the inertial frame for an orbit that starts within 1° of
    that plane, else the initial orbital plane (p along r₀, q = ĥ × p)."""
    r0 = [tr.c[k][0] for k in ("x_m", "y_m", "z_m")]
    v0 = [tr.c[k][0] for k in ("vx_mps", "vy_mps", "vz_mps")]
    h = [r0[1] * v0[2] - r0[2] * v0[1], r0[2] * v0[0] - r0[0] * v0[2], r0[0] * v0[1] - r0[1] * v0[0]]
    hn = math.sqrt(sum(c * c for c in h))
    if hn == 0 or abs(h[2]) / hn >= math.cos(math.radians(1.0)):
        return (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), ("x", "y", "the x–y plane of the inertial frame")
    rn = math.sqrt(sum(c * c for c in r0))
    p = [c / rn for c in r0]
    hh = [c / hn for c in h]
    q = (hh[1] * p[2] - hh[2] * p[1], hh[2] * p[0] - hh[0] * p[2], hh[0] * p[1] - hh[1] * p[0])
    return tuple(p), q, ("along r₀", "along ĥ × r₀", "the initial orbital plane")


def orbit_view(ax, tr):
    """The orbit projected on its plane (or x–y), equal scales, the body to scale when it shows."""
    au = max(tr.r) > 0.05 * AU_M
    s, unit = (AU_M, "AU") if au else (1e3, "km")
    p, q, names = orbit_plane_axes(tr)
    xyz = list(zip(tr.c["x_m"], tr.c["y_m"], tr.c["z_m"]))
    u = [(a * p[0] + b * p[1] + c * p[2]) / s for a, b, c in xyz]
    w = [(a * q[0] + b * q[1] + c * q[2]) / s for a, b, c in xyz]
    ax.plot(u, w, linewidth=1.2, label="trajectory", zorder=2)
    ax.plot(u[0], w[0], "o", color="green", label="start", zorder=3)
    ax.plot(u[-1], w[-1], "s", color="red", label="end", zorder=3)
    if au:
        ax.plot(0, 0, "*", color="orange", markersize=12, label=tr.body)
    else:
        from matplotlib.patches import Circle
        ax.add_patch(Circle((0, 0), tr.radius_m / s, color="#c1440e" if tr.body == "Mars" else "grey", alpha=0.8,
                            label=f"{tr.body} (R = {tr.radius_m / 1e3:g} km)", zorder=1))
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(f"{names[0]} [{unit}]")
    ax.set_ylabel(f"{names[1]} [{unit}]")
    ax.set_title(f"orbit in {names[2]}", fontsize=10)
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=8.5, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)


def constant(values, tol):
    finite = [v for v in values if math.isfinite(v)]
    return not finite or max(finite) - min(finite) <= tol


def drift_or_value(values, name, unit, scale, rel_tol, abs_tol):
    """(values, label, title) of a conserved-looking quantity: its drift from the initial value
    when it varies by less than max(rel_tol·|x0|, abs_tol), else the values themselves."""
    x0 = values[0]
    if math.isfinite(x0) and constant(values, max(rel_tol * abs(x0), abs_tol)):
        d = [(v - x0) / scale[1] for v in values]
        big = max((abs(v) for v in d if math.isfinite(v)), default=0.0)
        k = math.floor(math.log10(big)) if big > 0 else 0
        sup = str(k).translate(str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹"))
        unit_text = f"10{sup} {scale[2]}".strip() if k else scale[2]
        return ([v / 10 ** k for v in d], f"{name} − {name}₀ [{unit_text}]".replace(" []", ""),
                f"{name}: drift from {name}₀ = {x0 / scale[0]:.10g} {unit}".rstrip())
    return [v / scale[0] for v in values], f"{name} [{unit}]".replace(" []", ""), name


def ascent_figure(plt, tr, f):
    alt = [h / 1e3 for h in tr.c["altitude_m"]]
    q = tr.c["dynamic_pressure_pa"]
    qmax = max(v for v in q if math.isfinite(v))
    t_atm = max(t for t, v in zip(tr.t, q) if math.isfinite(v) and v >= 0.01 * qmax)
    zoom_end = nice_ceil(1.3 * (t_atm - tr.t[0])) + tr.t[0] if t_atm > tr.t[0] else tr.t[-1]
    zoom = zoom_end - tr.t[0] < 0.5 * (tr.t[-1] - tr.t[0])
    speed = [(tr.c["ground_speed_mps"], "ground speed (planet-relative)"), (tr.v, "inertial speed |v|")]
    mass = [(tr.c["mass_kg"], "mass")]
    if zoom:
        fig = plt.figure(figsize=(13, 17))
        gs = fig.add_gridspec(4, 2, height_ratios=[1, 1, 1, 1.7])
        window = (tr.t[0], zoom_end)
        wt = f"ascent through the atmosphere (first {zoom_end - tr.t[0]:g} s)"
        f.time_panel(fig.add_subplot(gs[0, 0]), [(alt, "altitude")], "altitude [km]", "altitude, whole flight")
        f.time_panel(fig.add_subplot(gs[0, 1]), [(alt, "altitude")], "altitude [km]", f"altitude, {wt}", window)
        f.time_panel(fig.add_subplot(gs[1, 0]), speed, "speed [m/s]", "speed, whole flight")
        f.time_panel(fig.add_subplot(gs[1, 1]), [(tr.c["mach"], "Mach")], "Mach number", f"Mach, {wt}", window)
        f.time_panel(fig.add_subplot(gs[2, 0]), mass, "mass [kg]", "mass, whole flight")
        f.time_panel(fig.add_subplot(gs[2, 1]), [([v / 1e3 for v in q], "q")], "dynamic pressure [kPa]",
                     f"dynamic pressure, {wt}", window)
        ground_track(fig.add_subplot(gs[3, :]), tr)
    else:
        fig = plt.figure(figsize=(13, 12))
        gs = fig.add_gridspec(3, 2)
        f.time_panel(fig.add_subplot(gs[0, 0]), [(alt, "altitude")], "altitude [km]", "altitude")
        f.time_panel(fig.add_subplot(gs[0, 1]), speed, "speed [m/s]", "speed")
        f.time_panel(fig.add_subplot(gs[1, 0]), [(tr.c["mach"], "Mach")], "Mach number", "Mach")
        f.time_panel(fig.add_subplot(gs[1, 1]), [([v / 1e3 for v in q], "q")], "dynamic pressure [kPa]",
                     "dynamic pressure")
        f.time_panel(fig.add_subplot(gs[2, 0]), mass, "mass [kg]", "mass")
        ground_track(fig.add_subplot(gs[2, 1]), tr)
    return fig


def orbit_figure(plt, tr, f):
    au = max(tr.r) > 0.05 * AU_M
    length = (AU_M, AU_M / 1e3, "1e-3 AU") if au else (1e3, 1.0, "m")
    lunit = "AU" if au else "km"
    panels = []
    if au:
        panels.append(([([r / AU_M for r in tr.r], "distance")], f"distance from the {tr.body} [AU]",
                       f"distance from the {tr.body}"))
    else:
        panels.append(([([h / 1e3 for h in tr.c["altitude_m"]], "altitude")], "altitude [km]",
                       f"altitude above the {tr.body} reference sphere ({tr.radius_m / 1e3:g} km)"))
    panels.append(([([v / 1e3 for v in tr.v], "|v|")], "inertial speed [km/s]", "inertial speed"))
    el = tr.elements()
    notes = []
    if el["a_m"] is not None and all(math.isfinite(a) for a in el["a_m"]):
        y, label, title = drift_or_value(el["a_m"], "a", lunit, length, 1e-6, 0.0)
        panels.append(([(y, "a")], label, "semi-major axis " + title))
    elif el["a_m"] is not None:  # unbound somewhere: the energy, which goes through 0 at escape
        energy = [0.5 * v * v / 1e6 - tr.mu / r / 1e6 for v, r in zip(tr.v, tr.r)]
        panels.append(([(energy, "specific orbital energy")], "specific orbital energy [km²/s²]",
                       "orbital energy v²/2 − μ/r (escape where it crosses 0)"))
    if el["e"] is not None:
        y, label, title = drift_or_value(el["e"], "e", "", (1.0, 1.0, ""), 0.0, 1e-6)
        panels.append(([(y, "e")], label, "eccentricity " + title))
    else:
        notes.append(tr.mu_note or f"semi-major axis and eccentricity need μ: body of radius {tr.radius_m:g} m "
                     "unknown, give --mu")
    y, label, title = drift_or_value(el["i_deg"], "i", "deg", (1.0, 1.0, "deg"), 0.0, 1e-6)
    panels.append(([(y, "i")], label, "inclination " + title))
    m = tr.c["mass_kg"]
    if all(math.isfinite(v) for v in m) and not constant(m, 1e-9 * abs(m[0])):
        panels.append(([(m, "mass")], "mass [kg]", "mass"))
    elif all(math.isfinite(v) for v in m):
        notes.append(f"mass constant, {m[0]:g} kg")
    thrust = tr.c["thrust_n"]
    if any(math.isfinite(v) and v != 0 for v in thrust):
        if constant(thrust, 1e-9 * max(abs(v) for v in thrust)):
            notes.append(f"thrust constant, {thrust[0]:g} N")
        else:
            panels.append(([(thrust, "thrust")], "thrust [N]", "thrust"))
    rows = (len(panels) + 1) // 2
    in_cell = not tr.rotating and len(panels) % 2 == 1  # the orbit view fills the free cell
    fig = plt.figure(figsize=(13, 3.8 * rows + (0 if in_cell else 6.5)))
    gs = fig.add_gridspec(rows + (0 if in_cell else 1), 2, height_ratios=[1] * rows + ([] if in_cell else [1.8]))
    for k, (curves, ylabel, title) in enumerate(panels):
        f.time_panel(fig.add_subplot(gs[k // 2, k % 2]), curves, ylabel, title)
    last = gs[rows - 1, 1] if in_cell else gs[rows, :]
    (ground_track if tr.rotating else orbit_view)(fig.add_subplot(last), tr)
    return fig, notes


def flat_figure(plt, tr, f):
    """Flight over a plane (no central sphere): altitude, vertical velocity, speed, mass."""
    panels = [([(tr.c["altitude_m"], "altitude")], "altitude [m]", "altitude"),
              ([(tr.c["vz_mps"], "v_z")], "vertical velocity v_z [m/s]", "vertical velocity"),
              ([(tr.v, "|v|")], "speed [m/s]", "speed")]
    m = tr.c["mass_kg"]
    if all(math.isfinite(v) for v in m) and not constant(m, 1e-9 * abs(m[0])):
        panels.append(([(m, "mass")], "mass [kg]", "mass"))
    rows = (len(panels) + 1) // 2
    fig = plt.figure(figsize=(13, 4.2 * rows + 0.8))
    gs = fig.add_gridspec(rows, 2)
    for k, (curves, ylabel, title) in enumerate(panels):
        f.time_panel(fig.add_subplot(gs[k // 2, k % 2]), curves, ylabel, title)
    return fig


def refined_figure(plt, tr, folder):
    """The parametrised (trajectory.csv) and refined (refined_trajectory.csv, refined_controls.csv)
    solutions together: altitude, speed, pitch, mass."""
    ref = Trajectory(os.path.join(folder, "refined_trajectory.csv"))
    cpath = os.path.join(folder, "refined_controls.csv")
    controls = read_csv(cpath)
    require_columns(cpath, controls, ["t_s", "pitch_deg"], "a refined_controls.csv of trajopt")
    ct = [as_float(r["t_s"]) for r in controls]
    pitch = [as_float(r["pitch_deg"]) for r in controls]
    end = max(tr.t[-1], ref.t[-1])
    div, unit = time_unit(end - min(tr.t[0], ref.t[0]), True)
    fig = plt.figure(figsize=(13, 9))
    gs = fig.add_gridspec(2, 2)
    panels = [
        ("altitude", "altitude [km]", [(tr.t, [h / 1e3 for h in tr.c["altitude_m"]], "parametrised", "-"),
                                        (ref.t, [h / 1e3 for h in ref.c["altitude_m"]], "refined", "-")]),
        ("speed", "inertial speed |v| [m/s]", [(tr.t, tr.v, "parametrised", "-"), (ref.t, ref.v, "refined", "-")]),
        ("pitch", "angle above the local horizontal [deg]",
         [(tr.t, tr.c["flight_path_angle_deg"] if "flight_path_angle_deg" in tr.c else [], "parametrised: flight-path angle", "--"),
          (ref.t, ref.c["flight_path_angle_deg"] if "flight_path_angle_deg" in ref.c else [], "refined: flight-path angle", "--"),
          (ct, pitch, "refined: thrust pitch", "-")]),
        ("mass", "mass [kg]", [(tr.t, tr.c["mass_kg"], "parametrised", "-"), (ref.t, ref.c["mass_kg"], "refined", "-")]),
    ]
    for k, (title, ylabel, curves) in enumerate(panels):
        ax = fig.add_subplot(gs[k // 2, k % 2])
        for t, y, label, style in curves:
            if y:
                ax.plot([v / div for v in t], y, style, label=label, linewidth=1.5)
        ax.set_xlabel(f"time since lift-off [{unit}]")
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        ax.grid(True, alpha=0.4)
        ax.legend(fontsize=8.5, loc="best")
    return fig


def plot_trajectory(args):
    path = args.run
    folder = path if os.path.isdir(path) else None
    if folder and os.path.exists(os.path.join(folder, "refined_trajectory.csv")):
        if not os.path.exists(os.path.join(folder, "trajectory.csv")):
            raise InputError(f"{args.run}: refined_trajectory.csv without the parametrised trajectory.csv")
        tr = Trajectory(os.path.join(folder, "trajectory.csv"), args.mu)
        plt = import_pyplot()
        fig = refined_figure(plt, tr, folder)
        kv = read_key_values(os.path.join(folder, "summary.csv"))
        title = args.title or kv.get("scenario", os.path.basename(os.path.abspath(folder)))
        masses = ""
        if kv.get("final_mass_kg") and kv.get("refined_final_mass_kg"):
            masses = (f": final mass {as_float(kv['final_mass_kg']):.3f} kg parametrised, "
                      f"{as_float(kv['refined_final_mass_kg']):.3f} kg refined")
        fig.suptitle(f"{title}, parametrised and refined steering{masses}", fontsize=13)
        fig.tight_layout(rect=(0, 0, 1, 0.97))
        save(fig, args)
        return
    if os.path.isdir(path):
        path = os.path.join(path, "trajectory.csv")
        if not os.path.exists(path):
            raise InputError(f"{args.run}: a folder without trajectory.csv (not a run/propagate output folder)")
    if args.mu is not None and not (args.mu > 0 and math.isfinite(args.mu)):
        raise InputError(f"--mu {args.mu}: must be a positive number (m³/s²)")
    tr = Trajectory(path, args.mu)
    plt = import_pyplot()  # after the input is known to be valid (a bad file fails fast)
    kv = read_key_values(os.path.join(os.path.dirname(os.path.abspath(path)), "summary.csv"))
    title = args.title or (f"{kv['scenario']} (trajopt {kv.get('command', '')})".replace(" ()", "")
                           if kv.get("scenario") else os.path.basename(os.path.dirname(os.path.abspath(path))))
    f = Figure(plt, tr, title)
    notes = []
    if tr.flat:
        fig, kind = flat_figure(plt, tr, f), "flight over a flat surface (no central body)"
    elif tr.atmospheric:
        fig, kind = ascent_figure(plt, tr, f), f"flight through the atmosphere of {tr.body}"
    else:
        (fig, notes), kind = orbit_figure(plt, tr, f), f"orbit about {tr.body}"
    fig.suptitle(f"{title}: {kind}" + (f" ({'; '.join(notes)})" if notes else ""), fontsize=13, y=0.995)
    top = 0.975
    fig.tight_layout(rect=(0, 0, 1, 0.955 if len(f.phases) > 1 else 0.98))
    f.phase_legend(fig, top)
    save(fig, args)


def configure(p):
    p.add_argument("run", help="a run directory or its trajectory.csv")
    p.add_argument("--mu", type=float, default=None,
                   help="gravitational parameter [m³/s²] for the orbital elements (default: from the body, "
                        "recognised by its radius)")


TRAJECTORY = Command("trajectory", "the panels that fit one trajectory (ascent or orbit); ground track", configure,
                     plot_trajectory)
