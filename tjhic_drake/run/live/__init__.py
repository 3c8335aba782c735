"""Live runs (``--live``): the scenario at real time in Meshcat, steered from the page.

* live_config.py: the scenario's ``live`` section (the F_d slider's range and rate).
* force_control.py: the F_d slider as a LeafSystem feeding the CTGM's force changes.
* readout.py: F_e against F_d in the page, as the run goes.
* session.py: the controls added to a run's diagram, and the real-time loop with its
  Pause and Stop buttons.
"""
