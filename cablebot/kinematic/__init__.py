"""The kinematic model (docs/model.md): the segment problem, its branches and continuation,
the one-cable forward kinematics, several cables, and the physical checks of a shape.
"""
