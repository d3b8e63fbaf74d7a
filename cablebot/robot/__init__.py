"""The robot and what acts on it, as value objects both models use: the robot's geometry
(model), its cables (cabling) and the loads on it (loads).
"""
