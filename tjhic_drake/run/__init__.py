"""The run layer: a scenario (loaded and validated once), the run's diagram of station,
controller and instruments, and everything a run writes."""
