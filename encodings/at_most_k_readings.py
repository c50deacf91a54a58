"""At most K readings: the sensor has at most K distinct outputs.

Not the same as --outputs K (exactly K); this one is closed under sub-covers.
"""

K = 3


def constrain(enc):
    enc.at_most(enc.user_vars, K)
