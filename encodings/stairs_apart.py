"""No reading conflates the stairs with the floor.

A label counts as 'stairs' if it contains STAIRS_TAG; every other label is
'floor'. Any set holding both kinds is forbidden.
"""

STAIRS_TAG = "stairs"


def constrain(enc):
    for labels, v in enc.cover_vars.items():
        kinds = {STAIRS_TAG in y for y in labels}
        if len(kinds) == 2:
            enc.add_clause([-v])
