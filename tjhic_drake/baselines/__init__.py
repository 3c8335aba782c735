"""The classical schemes TJ-HIC is compared with, each in the controller's slot
(controller.kind): Raibert-Craig hybrid position/force control, Khatib's operational
space control, Cartesian impedance. docs/comparison.md."""
