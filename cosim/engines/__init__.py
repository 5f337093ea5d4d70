"""The engines of :func:`ris_predictive_control.cosim.run.simulate`, one module each; each holds
only how it computes the predictions and the received powers of a realization."""
