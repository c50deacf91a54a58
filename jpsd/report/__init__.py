"""Stage 6, showing answers: text, JSON and JSON Lines, pictures, the HTML report.

:mod:`.reporters` (one reporter per format), :mod:`.render` (pictures) and :mod:`.html`
(the one-page report), drawn from :class:`~jpsd.report.findings.Findings`: the report
page's searches are run by :mod:`jpsd.tasks.page`, never here."""
