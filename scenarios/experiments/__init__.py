"""Experiments run from the command line (``uavsim filters``), outside the flight code.

* :mod:`scenarios.experiments.filters` -- the paper's section 5.1 track-prediction
  experiment: UKF, EKF and KF on a noisy turn, plain or through the agents' ADS-B path.
"""
