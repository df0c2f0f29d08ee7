"""The hoist drive profile's pieces, looked up case by case and for a whole batch at once."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hoistdyn.model.drive import Drive, PieceTable

drives = st.builds(
    lambda v, a, creep, end: Drive(
        v, a, None if creep is None else creep * v, None if creep is None else end
    ),
    st.floats(1e-4, 2.0),
    st.one_of(st.none(), st.floats(1e-3, 5.0)),
    st.one_of(st.none(), st.floats(0.01, 0.5)),
    st.one_of(st.just("lift-off"), st.floats(0.0, 3.0)),
)


@settings(max_examples=100, deadline=None)
@given(
    st.lists(drives, min_size=1, max_size=6),
    st.lists(st.floats(0.0, 6.0), min_size=6, max_size=6),
    st.lists(st.one_of(st.none(), st.floats(0.0, 3.0)), min_size=6, max_size=6),
)
def test_the_piece_table_finds_each_cases_piece(ds, times, switches):
    """PieceTable.at gives, bit for bit, the piece (start, u0, v0, acceleration) and the next
    breakpoint that Drive.piece_at gives each case, before and after a creep ends at lift-off."""
    B = len(ds)
    t = np.array(times[:B])
    table = PieceTable(ds, [None] * B)
    for stage in range(2):
        sw = (
            [None] * B
            if stage == 0
            else [s if d.creeps_until_lift_off else None for d, s in zip(ds, switches)]
        )
        if stage:
            for b, s in enumerate(sw):
                table.update(b, s)
        start, u0, v0, a, nxt = table.at(np.arange(B), t)
        for b, d in enumerate(ds):
            piece, nb = d.piece_at(t[b], sw[b])
            assert (start[b], u0[b], v0[b], a[b], nxt[b]) == (
                piece.start,
                piece.u0,
                piece.v0,
                piece.acceleration,
                nb,
            )
