"""Analyses: each takes models and returns results; none reads files or prints."""

__all__ = ["modes", "frequency", "simulate", "signals", "design_space", "sweep", "sample",
           "tune", "servo", "closed_loop", "fit", "modal_fit", "paper_check", "wing_mass"]
