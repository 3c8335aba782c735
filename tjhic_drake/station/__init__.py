"""The simulated hardware: :func:`make_station` builds the arm, its wrist sensor and pad,
and the table as one Diagram with a driver's ports."""

from tjhic_drake.station.make_station import WRENCH_PORT, make_station
from tjhic_drake.station.station_config import StationConfig

__all__ = ["StationConfig", "WRENCH_PORT", "make_station"]
