"""Independent checks: the Exudyn multibody model of the same crane and its comparison with the
analytical model (``hoistdyn validate``).

Imports :mod:`hoistdyn.model`, :mod:`hoistdyn.engine` and :mod:`hoistdyn.results`.
"""
