"""A study's pictures: each metric it names over the swept fields, a line plot for one
numeric field (bars for one of names, such as a study's cases) and a heat map for two,
into ``DIR/figures/<metric>.png`` (each written whole). Points that did not complete
are left out of lines and bars, and blank in maps."""

import math
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from tjhic_drake.atomic_files import write_atomically
from tjhic_drake.run.output_folder import FIGURES_DIR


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
    if not _numeric(data[x]):
        ax.bar(range(len(data)), data[metric].astype(float))
        ax.set_xticks(range(len(data)), [str(v) for v in data[x]], rotation=30,
                      ha="right", fontsize=7)
        ax.set_ylabel(metric)
        ax.grid(True, lw=0.3, axis="y")
        ax.set_title(f"{metric} per {x}", fontsize=9)
        return
    data = data.sort_values(x)
    ax.plot(data[x].astype(float), data[metric].astype(float), "o-")
    ax.set_xlabel(x)
    ax.set_ylabel(metric)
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
    image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
    fig.colorbar(image, ax=ax, label=metric)
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs])
    ax.set_yticks(range(len(ys)), [_label(v) for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    for i in range(len(ys)):
        for j in range(len(xs)):
            if not np.isnan(grid[i, j]):
                ax.text(j, i, f"{grid[i, j]:.3g}", ha="center", va="center",
                        fontsize=7, color="white")
    ax.set_title(f"{metric} (blank: not completed)", fontsize=9)


def _save(fig, target: Path) -> Path:
    target.parent.mkdir(parents=True, exist_ok=True)
    return write_atomically(target, lambda tmp: fig.savefig(tmp, format="png"))
