"""``python -m pipeline.report``: :func:`pipeline.report.page.main`."""

from pipeline.report.page import main

main()
