"""Planners a user would otherwise pick, on the same tasks as passive-arm's, for comparison.

``arai``: the multi-phase maneuvers of Arai et al. that the paper compares against;
``flatsys``: python-control's flat point-to-point solver given passive-arm's flat maps
(the ``baselines`` extra); ``crocoddyl_ocp``: box-constrained FDDP optimal control on the arm
(the ``crocoddyl`` extra); ``compare``: the comparison table.
"""
