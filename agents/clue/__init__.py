"""CLUE: confidence-aware model-based control with a meta-learned GP dynamics model.

The parts follow the paper's method section, one module each: the GP thermal dynamics model
(``gp``), meta kernel learning over reference buildings (``meta_kernel``), the uncertainty
threshold translation e* → ε (:mod:`agents.clue.threshold`, Eq. 11) and the agent that puts
them together with the confidence-aware MPPI planner (``agent``).
"""
