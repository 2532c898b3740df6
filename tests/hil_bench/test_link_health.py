"""One link-health model: the same faults, the same counts, for every network protocol.

A soft-PLC process serves both protocols on loopback; each link reaches it through a TCP
proxy that makes answers late, stalls, or sees the PLC restart behind it. Every test runs
once per URL scheme of :data:`hil_bench.links.SCHEMES` and checks what the link's
:class:`~hil_bench.links.base.LinkHealth` counted: misses, losses, whether the PLC is
alive. Durations are never asserted; a deadline only bounds how long a test waits.
"""

from __future__ import annotations

import contextlib
import time

import pytest
from liveruns import scenario_file
from tcpproxy import TcpProxy

from dpkit.yamlfile import ParameterError
from hil_bench.links import SCHEMES, open_link
from hil_bench.links.base import MISS_LIMIT, LinkHealth
from hil_bench.local_plc import softplc
from hil_bench.scenario import load_scenario
from hil_bench.targets import open_target
from plc.tags import TagRoles, load_tags

pytestmark = pytest.mark.network

TAGS = load_tags()
HEARTBEAT = TagRoles.of(TAGS).plc_heartbeat
PERIOD_S = 0.1
"""Between two exchanges (s): two scans of the soft-PLC's 50 ms task, so each finds the
heartbeat moved."""
TIMEOUT_S = 0.5
"""Budget of one exchange (s): loose, so that only a fault makes one late."""
LATE_S = 3 * TIMEOUT_S
"""How late a late answer comes (s): well past the budget."""
PORT = {"modbus": "modbus", "opc.tcp": "opcua"}
"""The soft-PLC's port of each scheme."""


def url_of(scheme: str, port: int) -> str:
    return {"modbus": f"modbus://127.0.0.1:{port}", "opc.tcp": f"opc.tcp://127.0.0.1:{port}/dp"}[
        scheme
    ]


@pytest.fixture(scope="module")
def plc():
    with softplc() as running:
        yield running


@contextlib.contextmanager
def linked(plc: dict, scheme: str, **options):
    """A link of ``scheme`` to the soft-PLC through a fresh proxy: (link, proxy)."""
    proxy = TcpProxy(plc[PORT[scheme]])
    opts = {"period_s": PERIOD_S, "timeout_s": TIMEOUT_S, **options}
    try:
        link = open_link(url_of(scheme, proxy.port), TAGS, opts)
        try:
            yield link, proxy
        finally:
            link.close()
    finally:
        proxy.close()


def exchange(link, k: int = 0) -> dict[str, float]:
    time.sleep(PERIOD_S)
    return link.exchange(k * PERIOD_S, {"GVL_IO.udiBenchHeartbeat": float(k)})


def until_alive(link, deadline_s: float = 30.0) -> int:
    """Exchange until fresh outputs come (at most ``deadline_s``): the exchanges taken."""
    health, end, n = link.health, time.monotonic() + deadline_s, 0
    while time.monotonic() < end:
        n += 1
        exchange(link, 100 + n)
        if health.alive and health.in_a_row == 0:
            return n
    raise AssertionError(f"no fresh outputs within {deadline_s} s: {health.last_error}")


def warm(link) -> dict[str, float]:
    """A few good exchanges: the PLC is alive, nothing missed."""
    for k in range(3):
        out = exchange(link, k)
    health = link.health
    assert health.alive and health.missed == 0 and health.losses == 0, health.last_error
    return out


# -- the model on its own: the README's numbers ---------------------------------------------


def test_the_backoff_doubles_from_a_tenth_of_a_second_to_two_and_a_connection_resets_it():
    health = LinkHealth(period_s=0.05, timeout_s=0.05)
    delays = [health.connect_failed(100.0, "refused") for _ in range(7)]
    assert delays == [0.1, 0.2, 0.4, 0.8, 1.6, 2.0, 2.0]
    assert not health.may_connect(101.99) and health.may_connect(102.0)  # 100 s + 2 s
    health.connected()
    assert health.may_connect(100.0) and health.connect_failed(100.0, "refused") == 0.1


def test_a_standing_heartbeat_is_a_miss_only_past_the_grace():
    """Grace: 1.5 periods of 0.1 s, the 0.05 s timeout being shorter: 0.15 s."""
    health = LinkHealth(period_s=0.1, timeout_s=0.05)
    health.connected()
    health.baseline(10.0, 7.0)
    assert health.alive
    assert health.answered(10.1, 0.001, 7.0) is None  # 0.1 s on: between two scans
    assert health.answered(10.2, 0.001, 7.0) is False  # 0.2 s on: a miss
    assert health.answered(10.3, 0.001, 7.0) is False
    assert health.alive and health.missed == health.in_a_row == 2
    assert health.answered(10.4, 0.001, 7.0) is False  # the third in a row: lost
    assert not health.alive and health.losses == 1 and "stuck at 7" in health.last_error
    assert health.answered(10.5, 0.001, 8.0) is True
    assert health.alive and health.in_a_row == 0 and health.missed == 3 and health.losses == 1


def test_round_trips_are_kept_in_a_bounded_ring_oldest_first():
    health = LinkHealth(period_s=0.05, timeout_s=0.05, window=4)
    rtts = [0.003, 0.001, 0.004, 0.001, 0.005, 0.009, 0.002, 0.006, 0.005, 0.003]
    for k, rtt in enumerate(rtts):
        health.answered(float(k), rtt, float(k))
    assert health.rtt_count == 10 and health.rtt_max_s == 0.009 and health.rtt_s == 0.003
    assert health.round_trips().tolist() == [0.002, 0.006, 0.005, 0.003]  # the last four
    assert health.rtt_percentiles(0, 50, 100) == pytest.approx([0.002, 0.004, 0.006])


# -- every protocol through real sockets ----------------------------------------------------


@pytest.mark.parametrize("scheme", list(SCHEMES))
def test_every_protocol_has_the_same_miss_limit(plc, scheme):
    with linked(plc, scheme) as (link, _):
        assert link.health.miss_limit == MISS_LIMIT == 3
        assert link.heartbeat_tag == HEARTBEAT  # by its role in the tag file


@pytest.mark.parametrize("scheme", list(SCHEMES))
def test_a_scenarios_miss_limit_reaches_the_link(plc, scheme, tmp_path):
    target = url_of(scheme, plc[PORT[scheme]])
    scenario = load_scenario(scenario_file(tmp_path, target, link=", miss_limit: 1"))
    with open_target(scenario, TAGS, tmp_path) as (link, _):
        assert link.health.miss_limit == 1


def test_a_miss_limit_below_one_is_refused_naming_the_key(tmp_path):
    path = scenario_file(tmp_path, "modbus://127.0.0.1:502", link=", miss_limit: 0")
    with pytest.raises(ParameterError, match=r"held\.yaml:\d+.*miss_limit"):
        load_scenario(path)


@pytest.mark.parametrize("scheme", list(SCHEMES))
@pytest.mark.parametrize(
    ("late", "miss_limit"), [(1, None), (2, None), (3, None), (1, 1)], ids=lambda v: str(v)
)
def test_late_answers_are_misses_and_the_nth_in_a_row_loses_the_plc(plc, scheme, late, miss_limit):
    """``late`` answers in a row, each past the budget: each is a miss that returns the
    last good outputs; the ``miss_limit``-th (3 by default, or as the scenario's ``link:``
    sets it) loses the PLC. The next answer in time brings it back."""
    options = {} if miss_limit is None else {"miss_limit": miss_limit}
    limit = miss_limit or MISS_LIMIT
    with linked(plc, scheme, **options) as (link, proxy):
        good = warm(link)
        health = link.health
        proxy.reply_delay_s = LATE_S
        alive = []
        for k in range(late):
            assert exchange(link, 10 + k) == good  # the last good outputs
            alive.append(health.alive)
        proxy.reply_delay_s = 0.0
        proxy.drain()
        assert health.missed == health.in_a_row == late
        assert alive == [k + 1 < limit for k in range(late)]
        assert health.losses == (1 if late >= limit else 0)
        until_alive(link)
        assert health.missed == late, health.last_error  # no miss after the late ones
        assert health.losses == (1 if late >= limit else 0)
        assert exchange(link, 50)[HEARTBEAT] > good[HEARTBEAT]


@pytest.mark.parametrize("scheme", list(SCHEMES))
def test_a_cold_first_answer_costs_no_miss(plc, scheme):
    """The PLC's first answers come later than an exchange's budget (a cold server): the
    link reads them when it connects, with the connection's budget, and starts alive."""
    proxy = TcpProxy(plc[PORT[scheme]])
    try:
        proxy.reply_delay_s = 1.5 * TIMEOUT_S  # within the 1 s a connection may take
        opts = {"period_s": PERIOD_S, "timeout_s": TIMEOUT_S}
        link = open_link(url_of(scheme, proxy.port), TAGS, opts)
        proxy.reply_delay_s = 0.0
        proxy.drain()
        try:
            health = link.health
            assert health.alive and health.missed == 0 and health.exchanges == 0
            warm(link)
        finally:
            link.close()
    finally:
        proxy.close()


@pytest.mark.parametrize("scheme", list(SCHEMES))
def test_a_network_stall_loses_the_plc_on_the_third_miss_and_it_comes_back(plc, scheme):
    with linked(plc, scheme) as (link, proxy):
        good = warm(link)
        health = link.health
        proxy.stall()
        alive = []
        for k in range(MISS_LIMIT):
            assert exchange(link, 10 + k) == good
            alive.append(health.alive)
        assert alive == [True, True, False] and health.losses == 1
        assert health.missed == health.in_a_row == MISS_LIMIT
        for k in range(5):  # still stalled: lost, and lost once
            exchange(link, 20 + k)
        assert not health.alive and health.losses == 1 and health.missed == MISS_LIMIT + 5
        proxy.heal()
        until_alive(link)
        assert health.alive and health.losses == 1 and health.reconnects >= 1


@pytest.mark.slow
@pytest.mark.parametrize("scheme", list(SCHEMES))
def test_a_plc_restart_is_one_loss_and_the_link_reconnects_by_itself(scheme):
    with softplc() as first:
        ports = {"modbus": first["modbus"], "opcua": first["opcua"]}
        with linked(first, scheme) as (link, _):
            good = warm(link)
            health = link.health
            first["process"].kill()
            first["process"].wait(10)
            alive = []
            for k in range(MISS_LIMIT):
                assert exchange(link, 10 + k) == good
                alive.append(health.alive)
            assert alive == [True, True, False] and health.losses == 1
            with softplc(ports=ports):  # the same addresses, a PLC that starts from scan 0
                until_alive(link)
                assert health.alive and health.losses == 1 and health.reconnects >= 1
