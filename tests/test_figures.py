"""The figures drawn from a log built here: SI units, mm where the errors are sub-mm,
the contact marked, the lines told apart, an inset around contact; and the default
figures of a scenario that lists none."""

import numpy as np
from pydrake.math import RotationMatrix

from test_metrics import T_CONTACT, synthetic_log
from tjhic_drake.run.figures import FigureSpec, default_figures, draw_figure


def lines(fig):
    return fig.axes[0].get_lines()


def test_units_scaling_contact_mark_and_styles():
    log = synthetic_log()
    log["X"][:, 0] += 2e-4 * np.sin(log["t"])             # a sub-mm error along x
    force = draw_figure(log, FigureSpec("force", "f"), RotationMatrix(), [0, 0, 1])
    ax = force.axes[0]
    assert ax.get_xlabel() == "Time (s)" and ax.get_ylabel() == "Force (N)"
    styles = {line.get_label(): line.get_linestyle() for line in lines(force)}
    assert len({styles[k] for k in ("measured (sensor)", "true contact force",
                                    "desired")}) == 3
    first = log["t"][np.argmax(np.abs(log["f_contact"][:, 2]) > 0.05)]  # the threshold
    assert T_CONTACT < first <= T_CONTACT + 0.001
    mark = [line for line in lines(force) if line.get_label() == "first contact"]
    assert len(mark) == 1 and mark[0].get_xdata()[0] == first
    inset = force.axes[1]                                    # the panel around contact
    assert inset.get_xlim()[0] == first - 0.2

    position = draw_figure(log, FigureSpec("position_error", "p"), RotationMatrix(),
                           [0, 0, 1])
    assert position.axes[0].get_ylabel() == "Position error (mm)"
    x = [line for line in lines(position) if line.get_label() == "x"][0]
    np.testing.assert_allclose(x.get_ydata(), -1e3 * 2e-4 * np.sin(log["t"]), atol=1e-12)

    tilted = draw_figure(log, FigureSpec("position_error", "p"),
                         RotationMatrix.MakeXRotation(0.3), [0, 0, 1])
    assert {line.get_label() for line in lines(tilted)} >= {"x_C", "y_C"}


def test_a_scenario_without_figures_gets_the_defaults():
    log = synthetic_log()
    assert [f.kind for f in default_figures(log)] == ["force", "position_error", "posture"]
    without_force = {k: v for k, v in log.items() if k != "F_d"}
    without_force["z"] = np.zeros((log["t"].size, 0))
    assert [f.kind for f in default_figures(without_force)] == ["position_error"]
