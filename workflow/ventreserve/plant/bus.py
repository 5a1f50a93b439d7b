"""Shared cooling bus allocation (paper Eqs. 4-5) and the decoupled reference."""

from __future__ import annotations

import numpy as np

SHARED = "shared"
DECOUPLED = "decoupled"
MODES = (SHARED, DECOUPLED)


def allocate_w(q_bus_w, q_cab_req_w, q_bat_req_w, battery_share=0.0, mode=SHARED, decoupled_capacity_w=0.0,
               unused=True):
    """Split the bus between cabin and battery [W].

    ``shared`` (paper Eq. 4-5): the battery may hold a reserved share
    ``battery_share * q_bus_w`` (0 for the paper's plain cabin-priority rule); the cabin is
    then served first from what is left, and the battery takes the remainder up to its
    request. ``decoupled``: cabin from the bus, battery from its own chiller of
    ``decoupled_capacity_w``, independent of the cabin.

    Returns ``(q_cab_w, q_bat_w, q_unused_w)``; ``q_cab + q_bat + q_unused`` equals the
    bus (plus the dedicated chiller in decoupled mode) to round-off. ``unused=False`` returns
    ``None`` for ``q_unused_w`` and skips its batch-sized operation (the plant's step, when no
    caller keeps the unused bus).
    """
    if mode == SHARED:
        if (type(battery_share) is float or np.ndim(battery_share) == 0) and battery_share == 0.0:
            # No reserved share (the paper's plain rule): the same arithmetic as below with a
            # zero reservation, without the batch-sized operations on zeros.
            q_cab_w = np.minimum(q_cab_req_w, q_bus_w)
            q_residual_w = q_bus_w - q_cab_w
            q_bat_w = np.minimum(q_bat_req_w, q_residual_w)
            return q_cab_w, q_bat_w, (q_residual_w - q_bat_w) if unused else None
        q_bat_reserved_w = np.minimum(q_bat_req_w, battery_share * q_bus_w)
        q_cab_w = np.minimum(q_cab_req_w, q_bus_w - q_bat_reserved_w)
        q_residual_w = q_bus_w - q_cab_w - q_bat_reserved_w
        q_bat_w = q_bat_reserved_w + np.minimum(q_bat_req_w - q_bat_reserved_w, q_residual_w)
        return q_cab_w, q_bat_w, (q_bus_w - q_cab_w - q_bat_w) if unused else None
    if mode == DECOUPLED:
        q_cab_w = np.minimum(q_cab_req_w, q_bus_w)
        q_bat_w = np.minimum(q_bat_req_w, decoupled_capacity_w)
        return q_cab_w, q_bat_w, (q_bus_w + decoupled_capacity_w - q_cab_w - q_bat_w) if unused else None
    raise ValueError(f"unknown allocation mode {mode!r}; expected one of {MODES}")
