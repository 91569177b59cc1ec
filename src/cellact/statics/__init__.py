"""Amplification through the layers, over a batch of designs.

Submodules: ``kinematics`` (exact rhombus trigonometry), ``network`` (the stiffness
network and the large-stroke equilibrium), ``roots`` (bracketed roots, vectorised),
``performance`` (stroke, force, stiffness, stress and energy of a design or a batch),
``lumped`` (the lumped elements of the dynamic model, derived from the stiffness network).
"""

__all__ = ["kinematics", "network", "roots", "performance", "lumped"]
