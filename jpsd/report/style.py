"""What every picture shares: colours, the font, and how a long label list is cut."""

from __future__ import annotations

_GOAL = {"color": "#1b7f3b", "fillcolor": "#d9f2e1", "style": "filled"}
_LOSE = {"color": "#b22222", "fillcolor": "#f8dada", "style": "filled"}
_FONT = {"fontname": "Helvetica", "fontsize": "11"}


def _labels(labels, limit: int = 4) -> str:
    labels = list(labels)
    if len(labels) > limit:
        return ",".join(labels[:limit]) + f",… ({len(labels)})"
    return ",".join(labels)
