"""Studies of many runs: sweeps and Monte Carlo samples, the design check and the codes' dynamic
factors, girder fatigue over the crane's duty (rainflow, EN 13001-3-1), modal convergence, the
comparison with the paper.

Imports :mod:`hoistdyn.model`, :mod:`hoistdyn.engine`, :mod:`hoistdyn.results` and :mod:`hoistdyn.checks`.
"""
