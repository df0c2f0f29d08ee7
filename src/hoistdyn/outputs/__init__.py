"""Outputs: the figures, the HTML run report, the design note, the fatigue note and the paper-comparison
table. They
receive results and studies and compute no physics.

Imports every stage below (model, engine, results, checks, studies); only :mod:`hoistdyn.cli` imports it.
"""
