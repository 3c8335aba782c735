"""Model-design tools of the REDIESTRO stand-in (not installed with tjhic_drake).

- ``rediestro.dh_robot``: data schema of models/rediestro/rediestro.yaml, its validation,
  the SDFormat writer and numpy DH kinematics (FK, Jacobian, condition numbers, augmented IK).
- ``rediestro.generate_model``: writes models/rediestro/rediestro.sdf from the YAML.
- ``rediestro.search_isotropic_design``: the isotropic-design search (needs scipy, the
  ``design`` extra).

Run the tools as modules with ``tools`` on the path; see tools/rediestro/README.md.
"""
