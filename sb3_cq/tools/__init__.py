"""Tools on top of the algorithm: ``demo`` (``python -m sb3_cq.tools.demo``, what ``make demo`` runs),
``watch`` (``python -m sb3_cq.tools.watch``: pictures and videos of a saved model) and ``callbacks`` (SB3
callbacks that log the robot's episodes and pictures to TensorBoard). Nothing is imported here."""
