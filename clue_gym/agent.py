"""The agent contract, re-exported from :mod:`agents.protocol` under its public names.

``clue_gym.agent.Agent`` is the name users and the harness know; the Protocols are defined in
``agents`` so that agents can use them without importing ``clue_gym``.
"""

from __future__ import annotations

from agents.protocol import (
    DECISION_KEYS,
    Agent,
    DecisionValue,
    SupportsFit,
    SupportsLastDecision,
    SupportsSave,
)

__all__ = [
    "DECISION_KEYS",
    "Agent",
    "DecisionValue",
    "SupportsFit",
    "SupportsLastDecision",
    "SupportsSave",
]
