"""Analyses: each takes models and returns results; none reads files or prints."""
