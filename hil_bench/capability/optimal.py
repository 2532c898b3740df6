"""``optimal`` allocation: what the hardware can do, as a linear programme (scipy HiGHS).

Variables: per azimuth its thrust components (fx, fy), a magnitude bound t and a power
bound p; per tunnel its thrust f and a power bound p; and the largest utilisation u.
Minimise u (plus a tiny weight on power) subject to:

- the thrusters balance the demand: ΣX = τ_X, ΣY = τ_Y, Σ(x·Y − y·X) = τ_N;
- an azimuth's (fx, fy) lies in a regular polygon of ``SIDES`` sides inscribed in the
  circle of radius t, and t ≤ u·max; a tunnel's f ≤ u·forward and −f ≤ u·reverse;
- p lies above each segment of the thruster's power curve (exact for a convex curve);
- the powers of an island sum to no more than its available power.

The demand holds when the programme is feasible with u ≤ 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from hil_bench.capability.allocation import Allocation
from hil_bench.capability.capacity import Capacity

SIDES = 72
"""Sides of the inscribed polygon of an azimuth's thrust circle (0.1 % short of it)."""
POWER_WEIGHT = 1e-9
"""Weight of total power (per W) beside u, to pick the leanest of equal solutions."""


@dataclass(frozen=True)
class Programme:
    """The linear programme of one capacity, all but the demand (the equality's right side).

    Attributes
    ----------
    c : ndarray
        Costs.
    a_ub, b_ub : ndarray
        Inequalities ``a_ub @ x <= b_ub``.
    a_eq : ndarray
        The balance rows (X, Y, N) whose right side is the demand.
    bounds : list of (float or None, float or None)
        Per variable.
    idx : dict
        Column of each (thruster index, role).
    """

    c: np.ndarray
    a_ub: np.ndarray
    b_ub: np.ndarray
    a_eq: np.ndarray
    bounds: list[tuple[float | None, float | None]]
    idx: dict[tuple[int, str], int]


_PROGRAMMES: dict[int, tuple[Capacity, Programme]] = {}
"""Programmes by ``id`` of their capacity (held, so that the id stays its own)."""
PROGRAMMES_KEPT = 16
"""A study asks hundreds of demands of a few capacities (one per case)."""


def allocate_optimal(cap: Capacity, tau_n: np.ndarray) -> Allocation:
    """Solve for thrusts that give ``tau_n`` [X (N), Y (N), N (N·m)] with ``cap``."""
    prog = programme(cap)
    idx, u = prog.idx, len(prog.c) - 1
    res = linprog(
        prog.c, A_ub=prog.a_ub, b_ub=prog.b_ub, A_eq=prog.a_eq, b_eq=tau_n,
        bounds=prog.bounds, method="highs",
    )  # fmt: skip
    if res.status != 0:
        return Allocation(False, {t.name: float("nan") for t in cap.thrusters})
    x = res.x
    thrust = {}
    for i, t in enumerate(cap.thrusters):
        if t.kind == "azimuth":
            thrust[t.name] = math.hypot(x[idx[(i, "fx")]], x[idx[(i, "fy")]])
        else:
            thrust[t.name] = float(x[idx[(i, "f")]])
    use = {t.name: t.utilisation(thrust[t.name]) for t in cap.thrusters}
    return Allocation(bool(x[u] <= 1.0 + 1e-9), use)


def programme(cap: Capacity) -> Programme:
    """The programme of ``cap``, built once and kept (the last :data:`PROGRAMMES_KEPT`)."""
    kept = _PROGRAMMES.get(id(cap))
    if kept is not None and kept[0] is cap:
        return kept[1]
    if len(_PROGRAMMES) >= PROGRAMMES_KEPT:
        del _PROGRAMMES[next(iter(_PROGRAMMES))]
    prog = build_programme(cap)
    _PROGRAMMES[id(cap)] = (cap, prog)
    return prog


def build_programme(cap: Capacity) -> Programme:
    """The programme of ``cap``: the module's formulation, the demand left out."""
    idx: dict[tuple[int, str], int] = {}
    cols: list[tuple[str, str]] = []  # (thruster, role) per variable
    for i, t in enumerate(cap.thrusters):
        roles = ("fx", "fy", "t", "p") if t.kind == "azimuth" else ("f", "p")
        for r in roles:
            idx[(i, r)] = len(cols)
            cols.append((t.name, r))
    u = len(cols)
    nvar = u + 1
    a_eq = np.zeros((3, nvar))
    a_ub: list[np.ndarray] = []
    b_ub: list[float] = []

    def row() -> np.ndarray:
        return np.zeros(nvar)

    phi = (np.arange(SIDES) + 0.5) * 2.0 * math.pi / SIDES
    apothem = math.cos(math.pi / SIDES)
    island_rows = [row() for _ in cap.island_power_w]
    c = np.zeros(nvar)
    c[u] = 1.0
    for i, t in enumerate(cap.thrusters):
        p = idx[(i, "p")]
        c[p] = POWER_WEIGHT
        island_rows[t.island][p] = 1.0
        slope = np.diff(t.power_w) / np.diff(t.thrust_n)
        offset = t.power_w[:-1] - slope * t.thrust_n[:-1]
        if t.kind == "azimuth":
            fx, fy, tm = idx[(i, "fx")], idx[(i, "fy")], idx[(i, "t")]
            a_eq[0, fx], a_eq[1, fy] = 1.0, 1.0
            a_eq[2, fx], a_eq[2, fy] = -t.y_m, t.x_m
            for ph in phi:
                r = row()
                r[fx], r[fy], r[tm] = math.cos(ph), math.sin(ph), -apothem
                a_ub.append(r)
                b_ub.append(0.0)
            r = row()
            r[tm], r[u] = 1.0, -t.max_n
            a_ub.append(r)
            b_ub.append(0.0)
            drive = tm
        else:
            f = idx[(i, "f")]
            a_eq[1, f] = 1.0
            a_eq[2, f] = t.x_m
            for sign, end in ((1.0, t.max_n), (-1.0, -t.min_n)):
                r = row()
                r[f], r[u] = sign, -end
                a_ub.append(r)
                b_ub.append(0.0)
            drive = f
        for k in range(slope.size):
            r = row()  # slope·thrust + offset − p ≤ 0
            r[drive], r[p] = slope[k], -1.0
            a_ub.append(r)
            b_ub.append(-offset[k])
    for r, watts in zip(island_rows, cap.island_power_w, strict=True):
        a_ub.append(r)
        b_ub.append(watts)
    bounds = [(None, None)] * nvar
    for (_, role), j in idx.items():
        if role in ("t", "p"):
            bounds[j] = (0.0, None)
    bounds[u] = (0.0, None)
    return Programme(c, np.array(a_ub), np.array(b_ub), a_eq, bounds, idx)
