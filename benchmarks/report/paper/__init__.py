"""The paper's section 4, reproduced: :class:`PaperReport` (one column) and the modules of its sections."""

from benchmarks.report.paper.core import PaperReport

__all__ = ["PaperReport"]
