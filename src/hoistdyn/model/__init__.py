"""The crane: case files and their checks, the duty ([fatigue]), the girder's modes and statics,
the hoist drive, and the non-dimensional equations of its regimes (the paper's eq. 1-31, LIFT-OFF-PHYSICS).

Imports nothing of hoistdyn's other stages (only :mod:`hoistdyn._compiled`, the compile options).
"""
