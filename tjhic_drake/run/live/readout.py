"""F_e against F_d in a live run's page: two read-only bars in Meshcat's panel."""

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import EventStatus

from tjhic_drake.leaf_system import PythonLeafSystem
from tjhic_drake.task_space import TASK_DIM

#: the readouts' labels (Meshcat's panel has sliders and buttons; a slider that the
#: run sets every period is a bar; moved by hand it is set back at the next period)
MEASURED = "readout: F_e (N)"
DESIRED = "readout: F_d (N)"
#: s between two updates of the readouts
READOUT_PERIOD = 0.1


class ForceReadout(PythonLeafSystem):
    """Every READOUT_PERIOD, the measured wrist force F_e and the desired F_d along the
    surface normal n_W (both N, negative pressing) shown in Meshcat's panel.

    Ports::

        F_e (6, the wrist sensor's), F_d (6, the CTGM's) ──▶ ForceReadout
    """

    def __init__(self, meshcat: Meshcat, normal_W: np.ndarray, limits,
                 desired: bool = True) -> None:
        """``desired``: whether there is an F_d to show (a controller that controls no
        force, gravity compensation, has none: only F_e is shown)."""
        super().__init__()
        self._meshcat = meshcat
        self._n = np.concatenate((np.asarray(normal_W, dtype=float), np.zeros(3)))
        low = limits[0]                  # live.force_limits' lowest (negative)
        self._ports = [(MEASURED, self.DeclareVectorInputPort("F_e", TASK_DIM))]
        if desired:
            self._ports.append((DESIRED, self.DeclareVectorInputPort("F_d", TASK_DIM)))
        for name, _ in self._ports:
            if name in meshcat.GetSliderNames():
                meshcat.DeleteSlider(name)
            # twice the slider's range below (a touchdown overshoots), a little above
            meshcat.AddSlider(name, 2 * low, -0.25 * low, 0.1, 0.0)
        self.DeclarePeriodicPublishEvent(READOUT_PERIOD, 0.0, self._show)

    def _show(self, context) -> EventStatus:
        for name, port in self._ports:
            self._meshcat.SetSliderValue(name, float(port.Eval(context) @ self._n))
        return EventStatus.Succeeded()
