"""A VOR-like timer sensor: every reading is an arc of a circular track.

Sets must be contiguous on the *circular* order of Y (last label next to the
first) and any two readings share at most one label (1-overlap), as for the
VOR track of the paper's Section 5.2. The circle is Y in its given order,
regardless of the world's own neighbor relation.
"""


def _arcs(n):
    arcs = set()
    for start in range(n):
        m = 0
        for length in range(n):
            m |= 1 << ((start + length) % n)
            arcs.add(m)
    return arcs


def constrain(enc):
    n = len(enc.observations)
    arcs = _arcs(n)
    for m, v in enc.mask_var.items():
        if m not in arcs:
            enc.add_clause([-v])
    for i in range(n):
        for j in range(i + 1, n):
            t = (1 << i) | (1 << j)
            enc.at_most([v for m, v in enc.mask_var.items() if m & t == t], 1)
