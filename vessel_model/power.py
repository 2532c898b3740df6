"""Diesel-electric power plant: generators on bus sections joined by bus ties.

Sections joined by closed ties form one island. Each island's available power
is its online generator rating less its fixed consumers. When the thrusters on
an island demand more than that, every one of them is phased back by the same
factor (fast load reduction), so that the island is never overloaded.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numba import njit

if TYPE_CHECKING:
    from vessel_model.power_params import PowerPlantParameters


class PowerPlant:
    """Generator and breaker states, and the power each thruster may draw.

    Attributes
    ----------
    gen_online : ndarray of bool
        Per generator.
    tie_closed : ndarray of bool
        Per bus tie.
    island : ndarray of int
        Island index of each section.
    bus_load_w, bus_available_w : ndarray
        Per section: electrical load, and available power of its island (W).
    gen_load_w : ndarray
        Per generator: its share of its island's load, by rating (W).
    """

    def __init__(self, params: PowerPlantParameters) -> None:
        self.params = params
        idx = {b: i for i, b in enumerate(params.buses)}
        self.gen_names = [g.name for g in params.generators]
        self.tie_names = [t.name for t in params.ties]
        self.gen_bus = np.array([idx[g.bus] for g in params.generators], np.int64)
        self.gen_rating_w = np.array([g.rated_kw * 1e3 for g in params.generators])
        self.gen_online = np.ones(len(params.generators), np.bool_)
        self.consumer_w = np.zeros(len(params.buses))
        for c in params.consumers:
            self.consumer_w[idx[c.bus]] += c.load_kw * 1e3
        self._tie_ends = [(idx[t.between[0]], idx[t.between[1]]) for t in params.ties]
        self.tie_closed = np.array([t.closed for t in params.ties], np.bool_)
        self.island = np.zeros(len(params.buses), np.int64)
        self.bus_load_w = np.zeros(len(params.buses))
        self.bus_available_w = np.zeros(len(params.buses))
        self.gen_load_w = np.zeros(len(params.generators))
        self._island_scratch = np.zeros((3, len(params.buses)))
        self._relabel()

    def bus_index(self, bus: str) -> int:
        """Index of section ``bus``."""
        return self.params.buses.index(bus)

    def _relabel(self) -> None:
        label = list(range(len(self.params.buses)))
        changed = True
        while changed:
            changed = False
            for (a, b), closed in zip(self._tie_ends, self.tie_closed, strict=True):
                if closed and label[a] != label[b]:
                    label[a] = label[b] = min(label[a], label[b])
                    changed = True
        self.island[:] = label

    def trip_generator(self, name: str) -> None:
        """Take generator ``name`` off line."""
        self.gen_online[self.gen_names.index(name)] = False

    def connect_generator(self, name: str) -> None:
        """Bring generator ``name`` on line."""
        self.gen_online[self.gen_names.index(name)] = True

    def set_tie(self, name: str, closed: bool) -> None:
        """Open or close bus tie ``name``; islands are recomputed."""
        self.tie_closed[self.tie_names.index(name)] = closed
        self._relabel()

    def total_online_w(self) -> float:
        """Online generator rating over the whole plant (W)."""
        return float(self.gen_rating_w[self.gen_online].sum())


@njit(cache=True, nogil=True)
def share_power(
    demand_w, thr_bus, island, gen_bus, gen_rating, gen_online, consumer_w,
    limit_out, bus_avail_out, scratch,
):  # pragma: no cover - compiled  # fmt: skip
    """Fast load reduction: the power each thruster may draw (W) into ``limit_out``.

    ``scratch`` is (3, n_sections): island generation, consumers and demand.
    """
    gen = scratch[0]
    cons = scratch[1]
    dem = scratch[2]
    for s in range(gen.shape[0]):
        gen[s] = 0.0
        cons[s] = 0.0
        dem[s] = 0.0
    for g in range(gen_bus.shape[0]):
        if gen_online[g]:
            gen[island[gen_bus[g]]] += gen_rating[g]
    for s in range(consumer_w.shape[0]):
        cons[island[s]] += consumer_w[s]
    for i in range(demand_w.shape[0]):
        dem[island[thr_bus[i]]] += demand_w[i]
    for s in range(bus_avail_out.shape[0]):
        bus_avail_out[s] = max(0.0, gen[island[s]] - cons[island[s]])
    for i in range(demand_w.shape[0]):
        k = island[thr_bus[i]]
        avail = max(0.0, gen[k] - cons[k])
        if gen[k] <= 0.0:
            limit_out[i] = -1.0  # island dead: no power at all
        elif dem[k] > avail:
            limit_out[i] = demand_w[i] * avail / dem[k]
        else:
            limit_out[i] = demand_w[i] + (avail - dem[k])


@njit(cache=True, nogil=True)
def account_loads(
    power_w, thr_bus, island, gen_bus, gen_rating, gen_online, consumer_w,
    bus_load_out, gen_load_out, scratch,
):  # pragma: no cover - compiled  # fmt: skip
    """Section loads and each online generator's share of its island's load (W)."""
    load = scratch[0]
    rating = scratch[1]
    for s in range(bus_load_out.shape[0]):
        bus_load_out[s] = consumer_w[s]
        load[s] = 0.0
        rating[s] = 0.0
    for i in range(power_w.shape[0]):
        bus_load_out[thr_bus[i]] += power_w[i]
    for s in range(bus_load_out.shape[0]):
        load[island[s]] += bus_load_out[s]
    for g in range(gen_bus.shape[0]):
        if gen_online[g]:
            rating[island[gen_bus[g]]] += gen_rating[g]
    for g in range(gen_bus.shape[0]):
        k = island[gen_bus[g]]
        if gen_online[g] and rating[k] > 0.0:
            gen_load_out[g] = load[k] * gen_rating[g] / rating[k]
        else:
            gen_load_out[g] = 0.0
