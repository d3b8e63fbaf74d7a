"""Inverse problems on the kinematic model: tip sensitivities, reach (the pull or pulls for a
target tip), design (the routing for a target) with its certificate, and the rod re-ranking.
"""
