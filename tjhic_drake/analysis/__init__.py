"""Analyses of the closed loop (station + TJ-HIC controller) beyond single runs:
:func:`closed_loop_modes`, the eigenvalues of the sampled closed loop linearized about
its contact equilibrium (tjhic_drake.analysis.modes)."""

from tjhic_drake.analysis.modes import (
    AnalysisError,
    ClosedLoop,
    ForceLoop,
    ModalAnalysis,
    Mode,
    SettleRecord,
    StateInfo,
    TickState,
    closed_loop_modes,
    measure_ringing,
)

__all__ = ["AnalysisError", "ClosedLoop", "ForceLoop", "ModalAnalysis", "Mode",
           "SettleRecord", "StateInfo", "TickState", "closed_loop_modes",
           "measure_ringing"]
