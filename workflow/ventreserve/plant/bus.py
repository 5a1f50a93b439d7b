"""Shared cooling bus allocation (paper Eqs. 4-5) and the decoupled reference."""

from __future__ import annotations

import numpy as np

SHARED = "shared"
DECOUPLED = "decoupled"
MODES = (SHARED, DECOUPLED)


def allocate_w(q_bus_w, q_cab_req_w, q_bat_req_w, battery_share=0.0, mode=SHARED, decoupled_capacity_w=0.0):
    """Split the bus between cabin and battery [W].

    ``shared`` (paper Eq. 4-5): the battery may hold a reserved share
    ``battery_share * q_bus_w`` (0 for the paper's plain cabin-priority rule); the cabin is
    then served first from what is left, and the battery takes the remainder up to its
    request. ``decoupled``: cabin from the bus, battery from its own chiller of
    ``decoupled_capacity_w``, independent of the cabin.

    Returns ``(q_cab_w, q_bat_w, q_unused_w)``; ``q_cab + q_bat + q_unused`` equals the
    bus (plus the dedicated chiller in decoupled mode) to round-off.
    """
    q_cab_w, q_bat_w = served_w(q_bus_w, q_cab_req_w, q_bat_req_w, battery_share, mode, decoupled_capacity_w)
    if mode == DECOUPLED:
        return q_cab_w, q_bat_w, q_bus_w + decoupled_capacity_w - q_cab_w - q_bat_w
    return q_cab_w, q_bat_w, q_bus_w - q_cab_w - q_bat_w


def served_w(q_bus_w, q_cab_req_w, q_bat_req_w, battery_share=0.0, mode=SHARED, decoupled_capacity_w=0.0):
    """``(q_cab_w, q_bat_w)`` of :func:`allocate_w` without the unused bus: the plant's step
    uses it when no caller keeps ``q_unused_w`` (one batch-sized operation less per step)."""
    if mode == SHARED:
        if (type(battery_share) is float or np.ndim(battery_share) == 0) and battery_share == 0.0:
            # No reserved share (the paper's plain rule): the same arithmetic as below with a
            # zero reservation, without the batch-sized operations on zeros.
            q_cab_w = np.minimum(q_cab_req_w, q_bus_w)
            return q_cab_w, np.minimum(q_bat_req_w, q_bus_w - q_cab_w)
        q_bat_reserved_w = np.minimum(q_bat_req_w, battery_share * q_bus_w)
        q_cab_w = np.minimum(q_cab_req_w, q_bus_w - q_bat_reserved_w)
        q_residual_w = q_bus_w - q_cab_w - q_bat_reserved_w
        return q_cab_w, q_bat_reserved_w + np.minimum(q_bat_req_w - q_bat_reserved_w, q_residual_w)
    if mode == DECOUPLED:
        return np.minimum(q_cab_req_w, q_bus_w), np.minimum(q_bat_req_w, decoupled_capacity_w)
    raise ValueError(f"unknown allocation mode {mode!r}; expected one of {MODES}")
