"""Two named observations never share a reading (no set holds both).

Edit PAIRS for your world. A label that is not in Y is an error (exit 2),
never silently skipped: a typo must not drop the constraint.
"""

PAIRS = [("y0", "y1")]


def constrain(enc):
    for a, b in PAIRS:
        both = enc.label_bit(a) | enc.label_bit(b)  # KeyError naming Y if a label is unknown
        for m, v in enc.mask_var.items():
            if m & both == both:
                enc.add_clause([-v])
