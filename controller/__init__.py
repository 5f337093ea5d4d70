"""Python reference of the predictive RIS beamforming controller.

Data flow (one module per stage): measurement -> :mod:`~.fixes` (screening) ->
:mod:`~.observer` -> :mod:`~.predictor` -> :mod:`~.beamformer` -> :mod:`~.lut`;
:mod:`~.ris_controller` composes them into one control step, the twin of the FMU's
``model.c``. :mod:`~.kalman` holds the reference predictors, :mod:`~.fmu` the paths of the
built FMUs. The C FMU in ``fmu_src/RISController/`` mirrors these modules name for name.
"""
