"""Hybrid A* for parking: lattice search over (x, y, yaw) with exact Reeds-Shepp expansion.

``config`` (search settings and the default portfolio), ``primitives`` (exact arcs),
``heuristics`` (obstacle-aware 2D distance), ``path`` (pieces and RS shortcuts), ``search`` (the
open/closed-list search) and ``solver`` (the backend: checks, portfolio, polishing).
"""
