"""The fabrication constraints of SPEC section 7, validated where they are made.

The library validates exactly as the CLI does: a bad value raises
:class:`ValueError` at construction (the CLI turns it into one line, exit 2),
so ``jpsd.enumerate(world, width=0)`` is an error, not an empty answer.

>>> Constraints(overlap=1).as_dict()
{'overlap': 1}
>>> Constraints(width=0)
Traceback (most recent call last):
...
ValueError: width must be a positive integer, got 0
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Constraints:
    """The fabrication constraints of SPEC section 7 (None/False = not asked)."""

    partition: bool = False
    contiguous: bool = False
    overlap: int | None = None
    width: int | None = None
    outputs: int | None = None

    def __post_init__(self) -> None:
        for name in ("partition", "contiguous"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        for name, least in (("overlap", 0), ("width", 1), ("outputs", 1)):
            v = getattr(self, name)
            if v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, int) or v < least:
                kind = "a positive integer" if least else "an integer >= 0"
                raise ValueError(f"{name} must be {kind}, got {v!r}")

    def as_dict(self) -> dict[str, object]:
        d: dict[str, object] = {}
        if self.partition:
            d["partition"] = True
        if self.contiguous:
            d["contiguous"] = True
        for k in ("overlap", "width", "outputs"):
            if getattr(self, k) is not None:
                d[k] = getattr(self, k)
        return d

    @property
    def pairwise_overlap(self) -> int | None:
        """The strictest pairwise intersection bound (partition is 0-overlap)."""
        if self.partition:
            return 0
        return self.overlap

    def closed_under_subcovers(self) -> bool:
        return self.outputs is None

    def conflicts_in(self, n_obs: int) -> str:
        """Why these constraints admit no cover of ``n_obs`` observations, or ''."""
        if self.width is not None and self.width > n_obs:
            return f"a reading of width {self.width} cannot exist with {n_obs} observations"
        if self.outputs is not None and self.outputs > (1 << n_obs) - 1:
            most = (1 << n_obs) - 1
            return f"{n_obs} observations have only {most} distinct sets, not {self.outputs}"
        if self.width is not None and self.outputs is not None:
            if self.width * self.outputs < n_obs:
                return (
                    f"{self.outputs} sets of width {self.width} cannot cover {n_obs} observations"
                )
        if self.partition and self.outputs is not None and self.outputs > n_obs:
            return f"a partition of {n_obs} observations has at most {n_obs} readings"
        return ""

    def many_note(self) -> str:
        """Said up front where every solution is an upper cover (there are often thousands)."""
        if self.partition or self.outputs is not None:
            what = "partition" if self.partition else f"{self.outputs}-output cover"
            return (
                f"every sufficient {what} is an upper cover here (none contains another), so "
                "there may be thousands: --limit N stops early, --partition --coarsest lists "
                "only the coarsest, jpsd optimize finds the cheapest"
            )
        if self.overlap is not None:
            return (
                "under --overlap the upper covers can number thousands: --limit N stops early, "
                "jpsd optimize finds the cheapest"
            )
        return ""

    def redundant(self) -> str:
        """A note when one constraint implies another."""
        if self.partition and self.overlap is not None:
            return (
                f"--partition with --overlap {self.overlap}: the overlap bound is implied "
                "(a partition is 0-overlap)"
            )
        return ""
