"""Calibration of the instruments from test-bench recordings, and their noise from the Allan
deviation (issue 15; spec section 3; ``docs/calibration.md``).

- :mod:`~strapdown.calibration.plan`: test plans in TOML (static positions, rates, oscillations,
  centrifuge runs at a site);
- :mod:`~strapdown.calibration.bench`: the truth ω, ω̇, W the table gives the block;
- :mod:`~strapdown.calibration.simulate`: the recordings a bench would give, and their reader;
- :mod:`~strapdown.calibration.parameters`: the identifiable ratios (C/H, B/H, …) and biases;
- :mod:`~strapdown.calibration.estimation`: equation error → output error fit, covariance,
  diagnostics, the plan check (Fisher σ);
- :mod:`~strapdown.calibration.allan`: Allan deviation and its noise fit;
- :mod:`~strapdown.calibration.report`: the sensor-block TOML and the report tables.

No plotting here: the figures are in :mod:`strapdown.calibration.figures`, imported by the
command only. The package imports none of its modules, so that registering the commands in
:mod:`strapdown.cli` costs no SciPy import; import the module you need.
"""
