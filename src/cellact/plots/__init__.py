"""Figures (matplotlib, object API: no global pyplot state)."""
