"""Live runs (``--live``): the scenario at real time in Meshcat, steered from the page.

* live_config.py: the scenario's ``live`` section (the F_d slider's range and rate).
* live_control.py: what every control shares (state, output port, poll).
* force_control.py: the F_d slider, feeding the CTGM's force changes.
* target_control.py: the target's x, y and yaw sliders, feeding its target changes.
* selection_toggle.py: the normal's force/position button, feeding its selection
  changes.
* readout.py: F_e against F_d in the page, as the run goes.
* session.py: the controls added to a run's diagram, and the real-time loop with its
  Pause and Stop buttons.
"""
