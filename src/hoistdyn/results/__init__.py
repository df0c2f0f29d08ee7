"""Results: :func:`simulate` and :class:`SimulationResult`, the batched runs behind it, the reported
quantities (summary metrics), one case's motion in physical units, the girder's fields and envelopes,
the moment's turning points in time (a fatigue count's history), the labelled dataset and the
provenance.

Imports :mod:`hoistdyn.model` and :mod:`hoistdyn.engine`.
"""
