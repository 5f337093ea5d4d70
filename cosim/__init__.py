"""Co-simulation: scenarios and profiles, the closed loop through any engine
(:func:`ris_predictive_control.cosim.run.simulate`), studies, reports, benchmarks and the
``ris-cosim`` command line.
"""
