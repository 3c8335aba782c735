"""A study's pictures: each metric it names over the swept fields, a line plot for one
numeric field (bars for one of names, such as a study's cases) and a heat map for two,
into ``DIR/figures/<metric>.png`` (each written whole). Points that did not complete
are left out of lines and bars, and blank in maps. Each metric is labelled with its unit
(the metrics registry's); a map's colour scale spans its data and is logarithmic when
the values are all positive and spread over more than LOG_SPREAD (one cell an order of
magnitude above the rest would otherwise paint every other one the same colour), a
line plot's value axis likewise."""

import math
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure

from tjhic_drake.atomic_files import write_atomically
from tjhic_drake.run.output_folder import FIGURES_DIR


#: max / min of a metric's values above which its scale is logarithmic
LOG_SPREAD = 20.0


def metric_label(metric: str) -> str:
    """``metric (unit)`` from the metrics registry (the name alone if it has none)."""
    from tjhic_drake.run.metrics import METRICS

    unit = METRICS[metric].unit if metric in METRICS else ""
    return f"{metric} ({unit})" if unit else metric


def _logarithmic(values: np.ndarray) -> bool:
    values = values[np.isfinite(values)]
    return bool(values.size > 1 and values.min() > 0
                and values.max() / values.min() > LOG_SPREAD)


def draw_study_figures(frame: pd.DataFrame, swept: list, metrics: list,
                       out_dir: Path) -> list:
    """The figures of the module docstring; the files written (none unless the study
    sweeps one or two fields and names its metrics)."""
    if not metrics or len(swept) not in (1, 2) or frame.empty:
        return []
    completed = frame[frame["status"] == "completed"] if "status" in frame else frame
    written = []
    for metric in metrics:
        if metric not in frame:
            continue
        fig = Figure(figsize=(6.4, 4.0), dpi=120)
        ax = fig.subplots()
        if len(swept) == 1:
            _line(ax, completed, swept[0], metric)
        else:
            _heat_map(fig, ax, completed, swept[0], swept[1], metric)
        fig.tight_layout()
        written.append(_save(fig, Path(out_dir) / FIGURES_DIR / f"{metric}.png"))
    return written


def _numeric(values) -> bool:
    try:
        [float(v) for v in values]
    except (TypeError, ValueError):
        return False
    return True


def _values(frame: pd.DataFrame, column: str) -> list:
    """The column's distinct values: sorted if numbers, else in the table's order."""
    if column not in frame:
        return []
    values = frame[column].dropna().unique().tolist()
    return sorted(values, key=float) if _numeric(values) else values


def _label(value) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


def _line(ax, frame, x: str, metric: str) -> None:
    data = frame[[x, metric]].dropna()
    values = data[metric].astype(float).to_numpy()
    if _logarithmic(values):
        ax.set_yscale("log")
    if not _numeric(data[x]):
        ax.bar(range(len(data)), data[metric].astype(float))
        ax.set_xticks(range(len(data)), [str(v) for v in data[x]], rotation=30,
                      ha="right", fontsize=7)
        ax.set_ylabel(metric_label(metric))
        ax.grid(True, lw=0.3, axis="y")
        ax.set_title(f"{metric} per {x}", fontsize=9)
        return
    data = data.sort_values(x)
    ax.plot(data[x].astype(float), data[metric].astype(float), "o-")
    ax.set_xlabel(x)
    ax.set_ylabel(metric_label(metric))
    if len(data) > 2 and data[x].astype(float).min() > 0 and \
            data[x].astype(float).max() / data[x].astype(float).min() > 30:
        ax.set_xscale("log")
    ax.grid(True, lw=0.3)
    ax.set_title(f"{metric} over {x}", fontsize=9)


def _heat_map(fig, ax, frame, x: str, y: str, metric: str) -> None:
    xs, ys = _values(frame, x), _values(frame, y)
    grid = np.full((len(ys), len(xs)), np.nan)
    for _, row in frame.iterrows():
        value = row.get(metric)
        if value is None or (isinstance(value, float) and math.isnan(value)):
            continue
        grid[ys.index(row[y]), xs.index(row[x])] = float(value)
    finite = grid[np.isfinite(grid)]
    if _logarithmic(grid):
        norm = LogNorm(finite.min(), finite.max())
    else:
        norm = Normalize(finite.min(), finite.max()) if finite.size else Normalize()
    image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis", norm=norm)
    fig.colorbar(image, ax=ax, label=metric_label(metric))
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs])
    ax.set_yticks(range(len(ys)), [_label(v) for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    for i in range(len(ys)):
        for j in range(len(xs)):
            if not np.isnan(grid[i, j]):
                light = norm(grid[i, j]) > 0.6        # viridis is light at its top
                ax.text(j, i, f"{grid[i, j]:.3g}", ha="center", va="center",
                        fontsize=7, color="black" if light else "white")
    ax.set_title(f"{metric} (blank: not completed)", fontsize=9)


def _save(fig, target: Path) -> Path:
    target.parent.mkdir(parents=True, exist_ok=True)
    return write_atomically(target, lambda tmp: fig.savefig(tmp, format="png"))
