"""Figures of the dynamics: Bode plots, mode shapes, time responses."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from cellact.analysis.frequency import FrequencyResponse, interpolated_peak
from cellact.analysis.modes import Mode, ModesResult

__all__ = ["bode_figure", "mode_shapes_figure", "time_response_figure", "wrapped_phase",
           "PHASE_LABEL"]

#: The phase convention of every Bode and FRF figure.
PHASE_LABEL = "phase (deg, wrapped to ±180°)"
_PHASE_TICKS = (-180, -90, 0, 90, 180)


def wrapped_phase(frequency_hz: np.ndarray, response: np.ndarray) -> tuple[np.ndarray,
                                                                           np.ndarray]:
    """(f, phase in degrees wrapped to (-180°, 180°]) of H, for plotting.

    Where the wrapped phase jumps by more than 180° between samples a NaN point is put
    between them, so the line breaks there instead of drawing a vertical stroke.
    """
    f = np.asarray(frequency_hz, dtype=float)
    phase = np.degrees(np.angle(np.asarray(response)))
    phase = np.where(phase <= -180.0, phase + 360.0, phase)
    jumps = np.flatnonzero(np.abs(np.diff(phase)) > 180.0) + 1
    if not len(jumps):
        return f, phase
    gap = np.sqrt(f[jumps - 1] * f[jumps])
    return np.insert(f, jumps, gap), np.insert(phase, jumps, np.nan)


def phase_axis(ax: Axes) -> None:
    """The phase axis of a Bode or FRF figure: the convention, its label and ticks."""
    ax.set_ylabel(PHASE_LABEL)
    ax.set_yticks(_PHASE_TICKS)
    ax.set_ylim(-190.0, 190.0)


def _peak_marks(f: np.ndarray, h: np.ndarray, natural_hz: np.ndarray) -> tuple[list[float],
                                                                                list[float]]:
    """Each resonance's peak (f, dB), interpolated between samples near its natural
    frequency; the response at the natural frequency where no peak is near it."""
    xs, ys = [], []
    for fn in natural_hz:
        fp, hp = interpolated_peak(f, h, near_hz=float(fn))
        if abs(math.log(fp / fn)) > 0.1:
            fp = float(fn)
            hp = float(np.exp(np.interp(math.log(fn), np.log(f), np.log(np.abs(h)))))
        xs.append(fp)
        ys.append(20 * math.log10(hp))
    return xs, ys


def bode_figure(response: FrequencyResponse, labels: Sequence[str] | None = None,
                title: str = "") -> Figure:
    """Magnitude (dB) and phase (deg, wrapped) against frequency, with resonance (▼, at the
    interpolated peak) and antiresonance (▲) markers."""
    fig = Figure(figsize=(6.8, 5.4), layout="constrained")
    mag_ax, ph_ax = fig.subplots(2, 1, sharex=True)
    given = list(labels) if labels else []
    names = [given[i] if i < len(given) and given[i] else
             (f"{response.output}/{response.input}" if len(response.response) == 1
              else f"response {i + 1}") for i in range(len(response.response))]
    f = response.frequency_hz
    handles: list[Line2D] = []
    for i, name in enumerate(names):
        h = response.response[i]
        line, = mag_ax.semilogx(f, response.magnitude_db[i], label=name)
        handles.append(line)
        ph_ax.semilogx(*wrapped_phase(f, h), color=line.get_color(), label=f"{name}, phase")
        if len(response.resonances_hz[i]):
            xs, ys = _peak_marks(f, h, response.resonances_hz[i])
            mag_ax.plot(xs, ys, "v", color=line.get_color(), ms=7, mfc="none",
                        label=f"{name}, resonance peaks")
        anti = response.antiresonances_hz[i]
        if len(anti):
            with np.errstate(divide="ignore"):
                mags = np.interp(np.log(anti), np.log(f), response.magnitude_db[i])
            mag_ax.plot(anti, mags, "^", color=line.get_color(), ms=7, mfc="none",
                        label=f"{name}, antiresonances")
    if any(len(r) for r in response.resonances_hz):
        handles.append(Line2D([], [], ls="none", marker="v", ms=7, mfc="none", color="0.2",
                              label="resonance (peak, interpolated)"))
    if any(len(a) for a in response.antiresonances_hz):
        handles.append(Line2D([], [], ls="none", marker="^", ms=7, mfc="none", color="0.2",
                              label="antiresonance (zero)"))
    mag_ax.set_ylabel(f"|H| (dB re 1 {response.unit})")
    phase_axis(ph_ax)
    ph_ax.set_xlabel("frequency (Hz)")
    mag_ax.set_title(title or f"{response.output} / {response.input}")
    for ax in (mag_ax, ph_ax):
        ax.grid(True, which="both", alpha=0.3)
    mag_ax.legend(handles=handles, fontsize="small")
    return fig


#: Most modes drawn by :func:`mode_shapes_figure`.
MAX_MODES = 6


def mode_shapes_figure(result: ModesResult, theta0: float, l1: float,
                       max_modes: int = MAX_MODES) -> Figure:
    """The lowest modes, one panel each, no overlap.

    A single unit is drawn deformed (the rhombus at rest dashed, in the mode solid, motion
    scaled, the suspended mass in orange), with the load above it: the coupling mass on
    link 4 and, for a flapping wing, the wing on its spring, displaced by its modal
    amplitude at the same scale. A chain is drawn as its unit strokes along the chain
    (unit index on the x axis, strokes over the largest), with the load's masses after
    the last unit at the same scale.
    """
    modes = result.modes[:max_modes]
    if not modes:
        raise ValueError("no modes to draw")
    if result.units == 1:
        return _single_unit_figure(modes, theta0, l1)
    return _stroke_figure(result, modes, theta0, l1)


def _stroke_figure(result: ModesResult, modes: Sequence[Mode], theta0: float,
                   l1: float) -> Figure:
    n = result.units
    extra = len(modes[0].load_shape)
    cols = 1 if len(modes) <= 3 else 2
    rows = math.ceil(len(modes) / cols)
    fig = Figure(figsize=(5.2 * cols, 0.6 + 1.7 * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, sharex=True, sharey=True, squeeze=False))
    units = np.arange(1, n + 1)
    dots = n <= 40
    load_name = "wing" if extra == 1 else "load"
    load_top = 1.15 * max([float(np.max(np.abs(m.load_shape))) for m in modes if extra]
                          or [1.0])
    gain = 2 * l1 * math.cos(theta0)   # unit stroke per radian of φ, at rest
    for ax, mode in zip(axes.T.ravel(), modes, strict=False):
        stroke = gain * mode.shape[0::2]                 # m per m of output
        scale = max(float(np.max(np.abs(stroke))), 1e-300)
        ax.axhline(0.0, color="0.5", lw=0.6, label="zero")
        ax.plot(units, stroke / scale, "o-" if dots else "-", ms=4, lw=1.3, color="C0",
                label=f"mode {mode.number}: {mode.frequency_hz:.4g} Hz, unit strokes")
        if extra:  # on their own scale: the wing can move many times the output
            twin = ax.twinx()
            twin.plot(n + 1 + np.arange(extra), mode.load_shape, "s", ms=7, color="C2",
                      label=f"mode {mode.number}: {load_name} displacement / output")
            twin.set_ylabel(f"{load_name} / output (1)", color="C2")
            twin.set_ylim(-load_top, load_top)
        how = mode.description.split(";")[0].split(" (")[0]
        ax.set_title(f"mode {mode.number}: {mode.frequency_hz:.4g} Hz" + (f" ({how})" if how
                                                                         else ""),
                     loc="left", fontsize="small")
        ax.grid(alpha=0.3)
        ax.set_ylabel("stroke / largest (1)")
    for ax in axes.ravel():
        ax.set_ylim(-1.15, 1.15)
    for ax in axes.T.ravel()[len(modes):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("unit along the chain (1 = base)")
    ticks = list(units) if n <= 20 else None
    if ticks is not None:
        labels = [str(u) for u in ticks]
        if extra:
            ticks += list(n + 1 + np.arange(extra))
            labels += ["wing" if extra == 1 else f"load {j + 1}" for j in range(extra)]
        for ax in axes[-1]:
            ax.set_xticks(ticks, labels)
    fig.suptitle(f"lowest {len(modes)} of {result.total_modes} modes: unit strokes along the "
                 "chain", fontsize="medium")
    return fig


def _single_unit_figure(modes: Sequence[Mode], theta0: float, l1: float) -> Figure:
    extra = len(modes[0].load_shape)
    height = 2 * l1 * math.sin(theta0) * (1 + 0.6) * 1e3      # drawn rhombus, mm
    tall = height * (1.25 + 0.8 * extra) / (2.2 * l1 * math.cos(theta0) * 1e3)
    width = 3.4
    fig = Figure(figsize=(width * len(modes) + 0.4, 1.3 + width * tall), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(modes), sharey=True))
    for ax, mode in zip(axes, modes, strict=True):
        phi, y = mode.shape[0::2], mode.shape[1::2]
        load = mode.load_shape * 1e3                            # mm per mm of output
        scale = math.radians(5) / max(float(np.max(np.abs(phi))), 1e-300)
        if len(load):
            scale = min(scale, 0.35 * height / max(float(np.max(np.abs(load))), 1e-300))
        _draw_chain(ax, theta0, l1, np.zeros_like(phi), np.zeros_like(y), "0.6", "--",
                    "at rest")
        top = _draw_chain(ax, theta0, l1, phi * scale, y * scale, "C0", "-",
                          "in the mode (motion scaled)")
        if len(load):
            _draw_load(ax, l1, height, top, scale * load)
            ratio = f"; wing / output {mode.load_shape[0]:+.3g}"
        else:
            ratio = ""
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_title(f"mode {mode.number}: {mode.frequency_hz:.4g} Hz{ratio}",
                     fontsize="medium")
        ax.set_xlabel("drawing, motion scaled (mm)")
    axes[0].set_ylabel("height (mm)")
    handles, names = axes[0].get_legend_handles_labels()
    shown = dict(zip(names, handles, strict=True))  # one entry per kind of part
    fig.legend(handles=list(shown.values()), labels=list(shown), loc="outside lower center",
               ncols=6, fontsize="small")
    return fig


def _draw_chain(ax: Axes, theta0: float, l1: float, phi: np.ndarray, y: np.ndarray,
                color: str, ls: str, label: str) -> float:
    """The units drawn one above the other; returns the height of the top apex, mm."""
    base = 0.0
    side = 0.6 * l1 * math.sin(theta0)
    for p, yp in zip(phi, y, strict=True):
        th = theta0 + p
        c, s = l1 * math.cos(th) * 1e3, l1 * math.sin(th) * 1e3
        sd = side * 1e3
        xs = [0, c, c, 0, -c, -c, 0]
        ys = [base, base + s, base + s + sd, base + 2 * s + sd, base + s + sd, base + s, base]
        ax.plot(xs, ys, color=color, ls=ls, lw=1.4, label=label)
        mid = base + s + sd / 2 + yp * 1e3
        ax.add_patch(Rectangle((-0.7 * c, mid - 0.15 * sd), 1.4 * c, 0.3 * sd,
                               color="C1" if ls == "-" else "0.8", alpha=0.6,
                               label="suspended mass" if ls == "-" else None))
        base += 2 * s + sd
    return base


def _draw_load(ax: Axes, l1: float, height: float, top: float, moves: np.ndarray) -> None:
    """The coupling mass on the top apex and the load's masses on springs above it (mm);
    ``moves`` are the masses' drawn displacements, the rest positions are dashed."""
    w = 0.35 * l1 * 1e3
    block = 0.12 * height
    ax.add_patch(Rectangle((-0.5 * w, top), w, block, color="0.35", alpha=0.8,
                           label="coupling mass"))
    gap = 0.55 * height
    below = top + block
    for j, dy in enumerate(moves):
        rest = top + block + (j + 1) * gap + j * block
        now = rest + float(dy)
        zig = np.linspace(below, now, 13)
        xs = 0.15 * w * np.array([0.0, *([1.0, -1.0] * 5), 1.0, 0.0])
        name = "wing" if len(moves) == 1 else f"load mass {j + 1}"
        ax.plot(xs, zig, color="0.3", lw=0.9, label=f"{name}'s spring")
        ax.plot([-0.9 * w, 0.9 * w, 0.9 * w, -0.9 * w, -0.9 * w],
                [rest, rest, rest + block, rest + block, rest], color="0.6", ls="--", lw=1.0,
                label=f"{name} at rest")
        ax.add_patch(Rectangle((-0.9 * w, now), 1.8 * w, block, color="C2", alpha=0.75,
                               label=name))
        below = now + block


def time_response_figure(time: np.ndarray, voltage: np.ndarray,
                         series: dict[str, np.ndarray], title: str = "") -> Figure:
    """Voltage and output displacement (mm) against time, one line per series."""
    fig = Figure(figsize=(6.8, 4.6), layout="constrained")
    v_ax, x_ax = fig.subplots(2, 1, sharex=True, height_ratios=(1, 2))
    v_ax.plot(time, voltage, color="0.3", lw=0.8, label="drive voltage")
    v_ax.set_ylabel("voltage (V)")
    for label, values in series.items():
        x_ax.plot(time, values * 1e3, lw=0.8, label=label)
    x_ax.set_ylabel("output displacement (mm)")
    x_ax.set_xlabel("time (s)")
    x_ax.legend(fontsize="small")
    for ax in (v_ax, x_ax):
        ax.grid(alpha=0.3)
    v_ax.set_title(title)
    return fig
