"""Checks shared by the algorithm, the wrappers and the reflexes (``sb3_cq.common.validation``): the
hyperparameters, the spaces, the reflex's outputs and the observations, each with the message that names
what is wrong. Nothing is imported here."""
