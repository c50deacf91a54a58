"""Two named observations never share a reading (no set holds both).

Edit PAIRS for your world; labels missing from Y are ignored.
"""

PAIRS = [("y0", "y1")]


def constrain(enc):
    for a, b in PAIRS:
        if a not in enc.observations or b not in enc.observations:
            continue
        for labels, v in enc.cover_vars.items():
            if a in labels and b in labels:
                enc.add_clause([-v])
