"""The wave-filtering figure: what the regulator's estimator made of the measurements.

Measured (DGNSS 1 moved from its antenna to the vessel's origin, gyro 1) and estimated
position and heading, the bias estimate as the environmental feed-forward it gives (body
frame), and the spectrum of each thruster's thrust demand over the graded part of the run
with the sea's peak frequency 1/Tp marked. The estimator's outputs are found by the roles
``estimate:NAME`` that ``run.json`` records (:data:`plc.tags.ESTIMATES`), the estimator
that ran by ``run.json``'s ``estimator``; a run whose log lacks them is named in the notes,
and the figure is not drawn when no run has them.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from scipy import signal

from hil_bench.report.axes import (
    column,
    finish_time_axes,
    lighter,
    new_figure,
    note,
    plot_series,
    thrusters,
)
from hil_bench.report.figures import plc_thrust_demand
from hil_bench.report.style import Style, Styled
from hil_bench.runlog import RunData
from plc.tags import ESTIMATES

SEGMENT_S = 200.0
"""Length of the Welch segments of the thrust spectra (s): a resolution of 0.005 Hz."""
MIN_SPECTRUM_S = 60.0
"""The shortest graded log a spectrum is computed from (s)."""
FMAX_HZ = 0.5
"""Upper end of the spectra's frequency axis (Hz): the DGNSS Nyquist frequency at 1 Hz."""
WAVE_PEAK_GID = "wave_peak"
"""``gid`` of the vertical line that marks the wave peak 1/Tp on a spectrum."""
MEASURED_REF = "pos1"
"""The position reference drawn as the measurement."""
ROWS = (
    ("north_m", "north (m)"),
    ("east_m", "east (m)"),
    ("heading_deg", "heading (deg)"),
    ("bias_x_kn", "bias X (kN)"),
    ("bias_y_kn", "bias Y (kN)"),
    ("bias_n_knm", "bias N (kN·m)"),
)
"""The time axes, top to bottom: estimate name and axis label."""


def estimate(run: RunData, name: str) -> np.ndarray | None:
    """The column of ``run``'s estimator output ``name`` (``north_m``, ``bias_x_kn``, ...),
    by the tag ``run.json`` records with the role ``estimate:<name>``; None if not logged."""
    tag = run.meta.get("roles", {}).get("estimates", {}).get(name)
    return None if tag is None else column(run, f"plc.{tag}")


def estimator_of(run: RunData) -> str:
    """Which estimator ran, from ``run.json``: ``lowpass``, ``observer``, or not known (a
    PLC with its own parameters)."""
    return run.meta.get("estimator") or "not known (the PLC's own parameters)"


def wave_period_s(run: RunData) -> float | None:
    """The peak period Tp (s) of the run's sea; None in calm water or if not recorded."""
    waves = run.meta.get("waves") or {}
    return waves.get("tp_s")


def missing(run: RunData) -> list[str]:
    """The estimator outputs (:data:`~plc.tags.ESTIMATES`) ``run``'s log does not have (or
    has no number of)."""
    logged = {name: estimate(run, name) for name in ESTIMATES}
    return [name for name, x in logged.items() if x is None or not np.isfinite(x).any()]


def skip_reason(runs: Styled) -> str | None:
    """Why the figure is not drawn (no run logged its estimator's outputs), or None."""
    if any(not missing(run) for run, _ in runs):
        return None
    roles = ", ".join(f"estimate:{name}" for name in ESTIMATES)
    return (f"no run's log has the estimator's outputs (the tags with the roles {roles} "
            "in the tag file the run used)")  # fmt: skip


def notes(runs: Styled) -> list[str]:
    """Which estimator each run ran, the sea's peak, and each run that lacks outputs."""
    out = []
    for run, style in runs:
        who = f"{style.label}: " if style.label else ""
        tp = wave_period_s(run)
        sea = "calm water" if tp is None else f"wave peak 1/Tp = {1.0 / tp:.3g} Hz (Tp {tp:g} s)"
        out.append(f"{who}estimator {estimator_of(run)}; {sea}.")
        if lacking := missing(run):
            out.append(f"{who}its log has no {', '.join(lacking)} (no estimate: role).")
    return out


def wave_filtering(runs: Styled) -> Figure:
    """Measured and estimated north, east and heading, the bias estimate (X, Y, N, body
    frame) against time, and the spectrum (kN²/Hz) of each thrust demand with the wave
    peak marked; titled with the estimator of each run."""
    units = [thr["name"] for kind in ("azimuth", "tunnel") for thr in thrusters(runs, kind)]
    spectrum_rows = max(1, math.ceil(len(units) / 2))
    fig = new_figure(len(ROWS) + spectrum_rows)
    top, bottom = fig.subfigures(2, 1, height_ratios=[len(ROWS), spectrum_rows])
    axes = list(top.subplots(len(ROWS), 1, sharex=True, squeeze=False)[:, 0])
    for ax, (name, _) in zip(axes, ROWS, strict=True):
        for run, style in runs:
            _time_series(ax, run, style, name)
        if not ax.lines:
            note(ax, f"{name}: not logged")
    finish_time_axes(axes, runs, [label for _, label in ROWS])
    spectra = bottom.subplots(spectrum_rows, 2, squeeze=False).ravel()
    for ax, unit in zip(spectra, units, strict=False):
        _spectra(ax, runs, unit)
    for ax in spectra[len(units) :]:
        ax.set_axis_off()
    fig.suptitle(_title(runs))
    return fig


def _title(runs: Styled) -> str:
    """``estimator: observer``, or in an overlay ``run 1: lowpass, run 2: observer``."""
    if len(runs) == 1 and not runs[0][1].label:
        return f"estimator: {estimator_of(runs[0][0])}"
    return ", ".join(f"{style.label}: {estimator_of(run)}" for run, style in runs)


def _time_series(ax: Axes, run: RunData, style: Style, name: str) -> None:
    """The run's measured (lighter) and estimated ``name`` on ``ax``; the bias alone."""
    t, est = column(run, "t_s"), estimate(run, name)
    if t is None or est is None:
        return
    measured = _measured(run, name)
    if name == "heading_deg":  # both near the set-point, clear of the 0/360 wrap
        sp = column(run, "sp.heading_deg")
        ref = sp if sp is not None else np.full_like(t, est[0])
        est = _near(est, ref)
        measured = None if measured is None else _near(measured, ref)
    if measured is not None and np.isfinite(measured).any():
        (line,) = ax.plot(t, measured, color=lighter(style.color), linestyle=style.linestyle,
                          linewidth=0.8, label=style.text("measured"))  # fmt: skip
        line.set_in_layout(False)
    what = "bias" if name.startswith("bias") else "estimated"
    plot_series(ax, t, est, style, what)


def _near(deg: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Angles ``deg`` written within ±180° of ``ref`` (deg)."""
    return ref + (deg - ref + 180.0) % 360.0 - 180.0


def _measured(run: RunData, name: str) -> np.ndarray | None:
    """What the sensors gave for ``name``: gyro 1 for the heading (deg), DGNSS 1 at the
    vessel's origin for north and east (m; its antenna offset from ``run.json`` rotated by
    gyro 1's heading); None for a bias, or when not logged."""
    if name == "heading_deg":
        return column(run, "sensor.gyro1_heading_deg")
    if name not in ("north_m", "east_m"):
        return None
    fix = column(run, f"sensor.{MEASURED_REF}_{name}")
    antenna = run.meta.get("vessel", {}).get("antennas_m", {}).get(MEASURED_REF)
    psi = column(run, "sensor.gyro1_heading_deg")
    if fix is None or antenna is None or psi is None:
        return None
    c, s = np.cos(np.radians(psi)), np.sin(np.radians(psi))
    x, y = antenna
    lever = c * x - s * y if name == "north_m" else s * x + c * y
    return fix - lever


def demand_spectrum(run: RunData, thruster: str) -> tuple[np.ndarray, np.ndarray] | None:
    """Welch spectrum of ``thruster``'s thrust demand over the graded part of ``run`` (from
    ``criteria.settle_s``): frequencies (Hz) and power spectral density (kN²/Hz), its mean
    taken out; None when not logged or shorter than :data:`MIN_SPECTRUM_S`."""
    name, t = plc_thrust_demand(run, thruster), column(run, "t_s")
    if name is None or t is None or len(t) < 2:
        return None
    settle_s = run.meta.get("criteria", {}).get("settle_s") or 0.0
    keep = t >= settle_s
    x = run.columns[name][keep]
    x = x[np.isfinite(x)]
    dt_s = float(np.median(np.diff(t)))
    if len(x) * dt_s < MIN_SPECTRUM_S:
        return None
    f_hz, psd = signal.welch(x, fs=1.0 / dt_s, nperseg=min(len(x), round(SEGMENT_S / dt_s)))
    return f_hz, psd


def _spectra(ax: Axes, runs: Styled, thruster: str) -> None:
    """Each run's spectrum of ``thruster``'s demand on a log axis, each run's wave peak."""
    peaks = set()
    for run, style in runs:
        spectrum = demand_spectrum(run, thruster)
        if spectrum is not None:
            f_hz, psd = spectrum
            band = (f_hz > 0.0) & (f_hz <= FMAX_HZ)
            ax.semilogy(f_hz[band], psd[band], color=style.color, linestyle=style.linestyle,
                        linewidth=1.1, label=style.text(estimator_of(run)))  # fmt: skip
        if (tp := wave_period_s(run)) is not None:
            peaks.add(1.0 / tp)
    if not ax.lines:
        note(ax, f"{thruster}: no demand logged over 60 s graded")
    for f_hz in sorted(peaks):
        ax.axvline(f_hz, color="green", linestyle=":", linewidth=1.0, gid=WAVE_PEAK_GID)
        ax.annotate(f"wave peak {f_hz:.3g} Hz", xy=(f_hz, 0.0), xycoords=ax.get_xaxis_transform(),
                    xytext=(3.0, 4.0), textcoords="offset points", fontsize=7,
                    color="green")  # fmt: skip
    ax.set_xlim(0.0, FMAX_HZ)
    ax.set_title(f"{thruster} thrust demand", fontsize=9)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("PSD (kN²/Hz)")
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper right")
