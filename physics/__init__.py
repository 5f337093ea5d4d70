"""The RIS physics the controller and the plant share, and the rules for the values users give.

- :mod:`~ris_predictive_control.physics.constants` - physical constants, the paper's defaults
  and the limits both languages apply (twin of ``fmu_src/RISController/constants.h``);
- :mod:`~ris_predictive_control.physics.geometry` - the RIS as a uniform planar array, distances
  and two-hop path lengths through its cells, phase wrapping;
- :mod:`~ris_predictive_control.physics.cell` - the varactor cell model Gamma(V);
- :mod:`~ris_predictive_control.physics.checks` - validators of user values (one per kind);
- :mod:`~ris_predictive_control.physics.datafiles` - readers of users' JSON and CSV files.

The controller (:mod:`ris_predictive_control.controller`) and the plant
(:mod:`ris_predictive_control.plant`) both build on this package and on nothing of each other.
"""
