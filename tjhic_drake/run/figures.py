"""The paper's figures, redrawn from a run's log (same quantities, axes and units).

A scenario lists the figures it reproduces (scenario field ``figures``); each has a
``kind``:

* ``force`` — contact force along the surface normal, actual (sensor) and desired, N
  (paper Figs. 2, 6, 8). The true contact force is drawn thin for reference.
* ``position_error`` — x and y position errors p_d − p on the task frame's axes (the
  surface's plane), m (Figs. 3, 7a, 9).
* ``orientation_error`` — the equivalent angle-axis error e_o(R_d, R), rad (Fig. 7b).
* ``posture`` — the additional task value, e.g. q2, rad (Figs. 4, 10).

Every figure has its units in SI symbols (s, N, m, rad), switched to mm or mrad where
the largest value is below 10 mm or 10 mrad (so sub-millimetre errors read as numbers,
not as an offset of 1e-4), a dotted line at first contact, and lines told apart by
style as well as colour. The force figure adds an inset around contact (the settling,
invisible on a 150 s axis). On a surface frame other than W the axes are labelled as
the surface's (x_C, y_C). A scenario that lists no figures gets DEFAULT_FIGURES.
"""

import dataclasses as dc
import re
import typing
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from tjhic_drake.errors import config_error, shorten
from tjhic_drake.run.metrics import force_windows, pose_errors
from tjhic_drake.run.output_folder import FIGURES_DIR, OutputWriter
from tjhic_drake.task_space import TASK_AXES
from tjhic_drake.validation import require_finite, require_one_of

KINDS = ("force", "position_error", "orientation_error", "posture")
#: What a figure's name may be (it becomes figures/<name>.png on every platform).
FIGURE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,99}")


@dc.dataclass
class FigureSpec:
    """One figure of a run.

    Attributes:
        kind: one of force, position_error, orientation_error, posture.
        name: file stem, e.g. "fig2_force" → figures/fig2_force.png.
        title: the caption, e.g. "Fig. 2 Force trajectories with posture control".
        ylim: [low, high], the paper's vertical axis range (widened when our data does
            not fit, so nothing is clipped); empty: automatic.
    """

    kind: str = "force"
    name: str = "force"
    title: str = ""
    ylim: typing.List[float] = dc.field(default_factory=list)

    def validate(self, field: str) -> None:
        require_one_of(f"{field}.kind", self.kind, KINDS)
        if not isinstance(self.name, str) or not FIGURE_NAME.fullmatch(self.name):
            raise config_error(f"{field}.name", self.name,
                               "must be a portable file name without folders or "
                               "extension: 1 to 100 letters, digits, '_', '-' or '.', "
                               "starting with a letter or digit, e.g. fig2_force")
        if self.ylim:
            low, high = (require_finite(f"{field}.ylim", y) for y in self.ylim) \
                if len(self.ylim) == 2 else (0.0, 0.0)
            if not low < high:
                raise config_error(f"{field}.ylim", self.ylim,
                                   "must be [low, high] with low < high, or empty")


#: The figures of a scenario that lists none (FigureSpec; posture only with an
#: additional task).
DEFAULT_FIGURES = (("force", "force", "Contact force along the surface normal"),
                   ("position_error", "position_error", "Position error on the surface"),
                   ("posture", "posture", "Additional task"))

#: Below this largest |value|, lengths are drawn in mm and angles in mrad.
SMALL = 0.01


def default_figures(log: dict) -> list:
    """DEFAULT_FIGURES for ``log``: the force figure only with a force task (F_d), the
    posture only with an additional task."""
    return [FigureSpec(kind, name, title) for kind, name, title in DEFAULT_FIGURES
            if not (kind == "force" and "F_d" not in log)
            and not (kind == "posture" and not log["z"].shape[1])]


def _scale(values: np.ndarray, ylim) -> float:
    """1000 (mm, mrad) where every |value|, and the figure's own range ``ylim``, is at
    most SMALL; else 1."""
    largest = max([float(np.nanmax(np.abs(values))) if values.size else 0.0]
                  + [abs(float(y)) for y in ylim])
    return 1e3 if largest <= SMALL else 1.0


def _plot_force(ax, log, n, ylim) -> float:
    t = log["t"]
    ax.plot(t, log["F_e"][:, :3] @ n, "-", color="C0", lw=1.2, label="measured (sensor)")
    if "f_contact" in log:        # (a hardware run has the sensor only)
        ax.plot(t, log["f_contact"] @ n, ":", color="C3", lw=1.2, label="true contact force")
    ax.plot(t, log["F_d"][:, :3] @ n, "--", color="k", lw=1.0, label="desired")
    ax.set_ylabel("Force (N)")
    return 1.0


def _plot_position_error(ax, log, R_WC, axes, ylim) -> float:
    e_p, _, _ = pose_errors(log, R_WC)
    scale = _scale(e_p[:, :2], ylim)
    ax.plot(log["t"], scale * e_p[:, 0], "-", label=axes[0])
    ax.plot(log["t"], scale * e_p[:, 1], "--", label=axes[1])
    ax.set_ylabel(f"Position error ({'mm' if scale > 1 else 'm'})")
    return scale


def _plot_orientation_error(ax, log, R_WC, axes, ylim) -> float:
    _, _, e_o = pose_errors(log, R_WC)
    scale = _scale(e_o, ylim)
    for i, (label, style) in enumerate(zip(axes[3:], ("-", "--", ":"))):
        ax.plot(log["t"], scale * e_o[:, i], style, label=label)
    ax.set_ylabel(f"Orientation error ({'mrad' if scale > 1 else 'rad'})")
    return scale


def _plot_posture(ax, log, label, ylim) -> float:
    scale = _scale(log["z"][:, 0] - log["z_d"][:, 0], ylim) if \
        np.nanmax(np.abs(log["z"][:, 0]), initial=0.0) <= SMALL else 1.0
    ax.plot(log["t"], scale * log["z"][:, 0], "-", label=label)
    ax.plot(log["t"], scale * log["z_d"][:, 0], "--", lw=0.8, label=f"{label} desired")
    ax.set_ylabel(f"{label} ({'mrad' if scale > 1 else 'rad'})")
    return scale


def contact_time(log: dict, n: np.ndarray) -> "float | None":
    """metrics.json's contact_time_s: the first time the normal (along ``n``) true
    contact force, or without it the sensor's, exceeds metrics.CONTACT_THRESHOLD_N
    (metrics.force_windows); None if the pad never touched."""
    force = log["f_contact"] if "f_contact" in log else log["F_e"][:, :3]
    first = force_windows(log["t"], force @ n, None).contact
    return None if first is None else float(log["t"][first])


def draw_figure(log: dict, spec: FigureSpec, R_WC, force_direction,
                posture_label: str = "q2") -> Figure:
    """The figure ``spec`` drawn from ``log``: forces along the task frame's normal
    R_WC force_direction, errors on the task frame's axes."""
    n = R_WC.matrix() @ np.asarray(force_direction, dtype=float)
    world = np.array_equal(R_WC.matrix(), np.eye(3))
    axes = TASK_AXES if world else tuple(f"{a}_C" for a in TASK_AXES)
    touchdown = contact_time(log, n)
    end = max(float(log["t"][-1]), 1e-3)
    zoom = spec.kind == "force" and touchdown is not None and end > touchdown + 1.0
    fig = Figure(figsize=(8.4, 3.6) if zoom else (6.4, 3.6), dpi=120)
    if zoom:
        ax, around = fig.subplots(1, 2, gridspec_kw={"width_ratios": [2.2, 1]})
    else:
        ax, around = fig.subplots(), None
    if spec.kind == "force":
        scale = _plot_force(ax, log, n, spec.ylim)
    elif spec.kind == "position_error":
        scale = _plot_position_error(ax, log, R_WC, axes, spec.ylim)
    elif spec.kind == "orientation_error":
        scale = _plot_orientation_error(ax, log, R_WC, axes, spec.ylim)
    else:
        scale = _plot_posture(ax, log, posture_label, spec.ylim)
    if spec.ylim:   # in SI units, scaled with the data
        low, high = ax.dataLim.intervaly
        ax.set_ylim(min(scale * spec.ylim[0], low), max(scale * spec.ylim[1], high))
    ax.set_xlim(0.0, end)
    if around is not None:
        _panel_around_contact(ax, around, touchdown, end)
    if touchdown is not None:
        for where in (ax, around) if around is not None else (ax,):
            where.axvline(touchdown, color="0.4", ls=":", lw=0.9,
                          label="first contact" if where is ax else None)
    ax.set_xlabel("Time (s)")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    if not world:
        ax.set_title(f"({', '.join(axes[:2])}: the surface's frame C)", fontsize=7, loc="right")
    if spec.title:
        ax.set_title(spec.title, fontsize=9)
    fig.tight_layout()
    return fig


def _panel_around_contact(ax, around, touchdown: float, end: float) -> None:
    """The force figure's second panel: its lines from 0.2 s before first contact to
    2 s after (or the end), the settling that a long run's axis hides."""
    for line in ax.get_lines():
        around.plot(*line.get_data(), line.get_linestyle(), color=line.get_color(),
                    lw=line.get_linewidth())
    window = (touchdown - 0.2, min(end, touchdown + 2.0))
    around.set_xlim(*window)
    t = ax.get_lines()[0].get_xdata()
    inside = (t >= window[0]) & (t <= window[1])
    if inside.any():
        data = np.concatenate([line.get_ydata()[inside] for line in ax.get_lines()])
        pad = 0.1 * (np.ptp(data) or 1.0)
        around.set_ylim(np.min(data) - pad, np.max(data) + pad)
    around.set_xlabel("Time (s)")
    around.grid(True, lw=0.3)
    around.set_title("around first contact", fontsize=8)


def write_figures(log: dict, specs: list, R_WC, force_direction, out_dir: Path,
                  posture_label: str = "q2", writer: "OutputWriter | None" = None
                  ) -> list[Path]:
    """Draws each FigureSpec from ``log`` (draw_figure) into out_dir/figures/<name>.png,
    each written whole or not at all; a figure that fails (say, a signal the log does not
    have) is reported in one line and costs only itself. Returns the files written."""
    writer = writer if writer is not None else OutputWriter(out_dir)
    written = []
    for spec in specs:
        name = f"{FIGURES_DIR}/{spec.name}.png"
        try:
            fig = draw_figure(log, spec, R_WC, force_direction, posture_label)
        except Exception as e:  # noqa: BLE001 -- one figure must not cost the others
            writer.failed[name] = shorten(f"not drawn: {type(e).__name__}: {e}", 200)
            continue
        path = writer.write(name, lambda tmp, fig=fig: fig.savefig(tmp, format="png"))
        if path is not None:
            written.append(path)
    return written
