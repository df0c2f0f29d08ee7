"""The engine: the event-driven loop that carries a batch of cases through their regimes, the closed
form and RK4 solvers, and the guaranteed event and peak searches (unit-free, compiled kernels).

Imports :mod:`hoistdyn.model` only.
"""
