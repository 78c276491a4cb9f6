"""Calibration of the default plant (``gsxr1000``) against the study's published characteristics (docs/problem.md).

Modules: :mod:`~synth.calibration.parameter_set` (the parameter file, provenance, loader),
:mod:`~synth.calibration.targets` (target numerics on linear models),
:mod:`~synth.calibration.linear_models` (engine adapter), :mod:`~synth.calibration.measure`
(the published numeric targets), :mod:`~synth.calibration.trends` (qualitative trends),
:mod:`~synth.calibration.calibrate` (the fit), :mod:`~synth.calibration.report`,
:mod:`~synth.calibration.artefact` (the shipped grid), :mod:`~synth.calibration.plots`.

The commands ``synth plant calibrate`` and ``synth plant plot``: :mod:`synth.cli.plant_calibration`.
"""
