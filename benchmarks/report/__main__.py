"""``python -m benchmarks.report DIR``: rebuild a suite's plots and reports from its CSVs."""

from benchmarks.report import main

raise SystemExit(main())
