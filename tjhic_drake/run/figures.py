"""The paper's figures, redrawn from a run's log (same quantities, axes and units).

A scenario lists the figures it reproduces (scenario field ``figures``); each has a
``kind``:

* ``force`` — contact force along the surface normal, actual (sensor) and desired, N
  (paper Figs. 2, 6, 8). The true contact force is drawn thin for reference.
* ``position_error`` — x and y position errors p_d − p on the task frame's axes (the
  surface's plane), m (Figs. 3, 7a, 9).
* ``orientation_error`` — the equivalent angle-axis error e_o(R_d, R), rad (Fig. 7b).
* ``posture`` — the additional task value, e.g. q2, rad (Figs. 4, 10).
"""

import dataclasses as dc
import re
import typing
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from tjhic_drake.errors import config_error, shorten
from tjhic_drake.run.metrics import pose_errors
from tjhic_drake.run.output_folder import FIGURES_DIR, OutputWriter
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


def _plot_force(ax, log, n):
    t = log["t"]
    ax.plot(t, log["F_e"][:, :3] @ n, label="actual")
    ax.plot(t, log["F_d"][:, :3] @ n, "--", label="desired")
    if "f_contact" in log:        # (a hardware run has the sensor only)
        ax.plot(t, log["f_contact"] @ n, lw=0.6, alpha=0.6, label="true contact force")
    ax.set_ylabel("Force (N)")


def _plot_position_error(ax, log, R_WC):
    e_p, _, _ = pose_errors(log, R_WC)
    ax.plot(log["t"], e_p[:, 0], label="X")
    ax.plot(log["t"], e_p[:, 1], label="Y")
    ax.set_ylabel("Position error (M)")


def _plot_orientation_error(ax, log, R_WC):
    _, _, e_o = pose_errors(log, R_WC)
    for i, label in enumerate(("alpha", "beta", "gamma")):
        ax.plot(log["t"], e_o[:, i], label=label)
    ax.set_ylabel("Orientation error (Radians)")


def _plot_posture(ax, log, label="q2"):
    ax.plot(log["t"], log["z"][:, 0], label=label)
    ax.plot(log["t"], log["z_d"][:, 0], "--", lw=0.8, label=f"{label} desired")
    ax.set_ylabel(f"{label} (Radians)")


def draw_figure(log: dict, spec: FigureSpec, R_WC, force_direction,
                posture_label: str = "q2") -> Figure:
    """The figure ``spec`` drawn from ``log``: forces along the task frame's normal
    R_WC force_direction, errors on the task frame's axes."""
    n = R_WC.matrix() @ np.asarray(force_direction, dtype=float)
    fig = Figure(figsize=(6.4, 3.6), dpi=120)
    ax = fig.subplots()
    if spec.kind == "force":
        _plot_force(ax, log, n)
    elif spec.kind == "position_error":
        _plot_position_error(ax, log, R_WC)
    elif spec.kind == "orientation_error":
        _plot_orientation_error(ax, log, R_WC)
    else:
        _plot_posture(ax, log, posture_label)
    if spec.ylim:
        low, high = ax.dataLim.intervaly
        ax.set_ylim(min(spec.ylim[0], low), max(spec.ylim[1], high))
    ax.set_xlim(0.0, max(float(log["t"][-1]), 1e-3))
    ax.set_xlabel("Time (S)")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    if spec.title:
        ax.set_title(spec.title, fontsize=9)
    fig.tight_layout()
    return fig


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
