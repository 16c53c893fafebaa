"""``python -m benchmarks.suites SUITE``: run a named benchmark suite (:mod:`benchmarks.suites.run`)."""

from benchmarks.suites.run import main

raise SystemExit(main())
