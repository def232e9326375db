"""cocotb test bench of rtl_model's unit with the Python bit-true model as the reference
(docs/interop.md). It is an example and a test: tests/interop.rs runs it under Icarus and
Verilator on three configurations, and on a corrupted ROM word and a flipped output bit,
which it must catch.

    driver --rst, ce, in_valid, in_*--> brdf_top (the vector set's unit) --out_valid, out-->
      |                                   |                                          |
      | random traffic: bubbles,          +--> monitor: the ports every cycle -------+
      | stalls (ce low), resets                  input taken  -> unit.eval_one(row) -> FIFO
                                                 output taken -> compare with the FIFO's head
                                                 reset        -> FIFO flushed (tokens lost)

The configuration is the vector set's (CHEBRDF_VECTORS: a directory from `chebrdf export`,
whose params.vh the RTL was compiled with and whose manifest.json the model is built from).
CHEBRDF_TRANSACTIONS (default 2000) and CHEBRDF_SEED (default 1) set the traffic.
"""

import collections
import math
import os
import random

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge, RisingEdge

import chebrdf

# Exponents drawn more often than the log-uniform rest, so that every run reads these ROM
# words many times (the corrupted-ROM test corrupts the word of n = 32).
FOCUS = [1, 8, 32, 100, 512, 1000]


def stimulus(unit, count, rng):
    """Rows of port codes: 70 % unit vectors near the highlight (quantised as the CLI
    quantises them), 30 % random codes over every port's whole range."""
    params = unit.params
    n_max, w_n = params["N_MAX"], params["W_N"]
    vectors = (len(unit.ports) - 1) // 3
    k_float = count * 7 // 10
    nprng = np.random.default_rng(rng.getrandbits(32))
    n = nprng.normal(size=(k_float, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    others = []
    for _ in range(vectors - 1):
        v = n + nprng.uniform(0.0, 0.6) * nprng.normal(size=(k_float, 3))
        others.append(v / np.linalg.norm(v, axis=1, keepdims=True))
    exps = np.array(
        [
            rng.choice(FOCUS) if rng.random() < 0.3 else int(math.exp(rng.uniform(0, math.log(n_max))))
            for _ in range(k_float)
        ]
    ).clip(1, n_max)
    rows = [list(map(int, r)) for r in unit.quantise(n, *others, exps)]
    lo, hi = -(1 << (params["W_IN"] - 1)), (1 << (params["W_IN"] - 1)) - 1
    for _ in range(count - k_float):
        rows.append([rng.randint(lo, hi) for _ in range(3 * vectors)] + [rng.randrange(1 << w_n)])
    rng.shuffle(rows)
    return rows


class Scoreboard:
    """The expected outputs of the transactions in flight, in order."""

    def __init__(self, log):
        self.log = log
        self.fifo = collections.deque()
        self.accepted = []
        self.compared = 0
        self.flushed = 0
        self.mismatches = []

    def expect(self, code, row, cycle):
        self.fifo.append((code, row, cycle))
        self.accepted.append(row)

    def got(self, code, cycle):
        self.compared += 1
        if not self.fifo:
            self.mismatches.append(f"cycle {cycle}: output {code} with no transaction in flight")
            return
        want, row, taken = self.fifo.popleft()
        if code != want:
            self.mismatches.append(
                f"cycle {cycle}: out = {code}, model {want} (input {row} taken at cycle {taken})"
            )
            if len(self.mismatches) <= 10:
                self.log.error(self.mismatches[-1])

    def flush(self):
        self.flushed += len(self.fifo)
        self.fifo.clear()


def signed(handle):
    return handle.value.signed_integer


async def monitor(dut, unit, sb, ports):
    """Every cycle at mid-period: an output taken (ce, out_valid), then a reset's flush,
    then an input taken (ce, in_valid, in_ready, no reset), as docs/design.md defines them."""
    cycle = 0
    while True:
        await FallingEdge(dut.clk)
        rst, ce = int(dut.rst.value), int(dut.ce.value)
        if ce and int(dut.out_valid.value):
            sb.got(int(dut.out.value), cycle)
        if rst:
            sb.flush()
        elif ce and int(dut.in_valid.value) and int(dut.in_ready.value):
            row = [signed(p) for p in ports[:-1]] + [int(ports[-1].value)]
            sb.expect(unit.eval_one(row), row, cycle)
        cycle += 1


def drive(ports, row, masks):
    for p, c, m in zip(ports, row, masks):
        p.value = c & m


@cocotb.test()
async def random_traffic(dut):
    """Random transactions with bubbles, stalls and resets; every output against the model."""
    vectors = os.environ["CHEBRDF_VECTORS"]
    count = int(os.environ.get("CHEBRDF_TRANSACTIONS", "2000"))
    rng = random.Random(int(os.environ.get("CHEBRDF_SEED", "1")))
    unit = chebrdf.Unit.from_config(os.path.join(vectors, "manifest.json"))
    dut._log.info("model: %r, latency %d", unit, unit.latency)
    ports = [getattr(dut, name) for name in unit.ports]
    masks = [(1 << len(p)) - 1 for p in ports]
    rows = stimulus(unit, count, rng)

    for p in ports:
        p.value = 0
    dut.rst.value, dut.ce.value, dut.in_valid.value = 1, 1, 0
    sb = Scoreboard(dut._log)
    cocotb.start_soon(Clock(dut.clk, 10, units="ns").start())
    cocotb.start_soon(monitor(dut, unit, sb, ports))

    pending, sent, took, reset_left, cycles = None, 0, False, 2, 0
    while sent < len(rows) or pending is not None:
        await RisingEdge(dut.clk)
        if took:
            pending, sent = None, sent + 1
        if reset_left == 0 and rng.random() < 0.002:
            reset_left = 2  # a two-cycle pulse mid-run
        rst = reset_left > 0
        reset_left = max(0, reset_left - 1)
        ce = rng.random() < 0.9
        if pending is None and sent < len(rows) and rng.random() < 0.8:
            pending = rows[sent]
        dut.rst.value, dut.ce.value, dut.in_valid.value = int(rst), int(ce), int(pending is not None)
        # Without a valid input the data ports carry random codes: nothing may leak through.
        drive(ports, pending or [rng.getrandbits(64) for _ in ports], masks)
        await FallingEdge(dut.clk)
        took = pending is not None and not rst and ce and int(dut.in_ready.value) == 1
        cycles += 1
    await RisingEdge(dut.clk)
    dut.in_valid.value, dut.ce.value, dut.rst.value = 0, 1, 0
    for _ in range(unit.latency + 4):
        await RisingEdge(dut.clk)

    dut._log.info(
        "%d cycles, %d inputs taken, %d outputs compared, %d flushed by resets, %d mismatches",
        cycles, len(sb.accepted), sb.compared, sb.flushed, len(sb.mismatches),
    )
    assert not sb.mismatches, f"{len(sb.mismatches)} mismatches, first: {sb.mismatches[0]}"
    assert not sb.fifo, f"{len(sb.fifo)} transactions never came out"
    assert sb.compared + sb.flushed == len(sb.accepted) and sb.compared > count // 2
    # The batch path (the fast kernel) agrees with the per-transaction one on the same rows.
    batch = unit.eval(np.array(sb.accepted, dtype=np.int64))
    assert [unit.eval_one(r) for r in sb.accepted[:200]] == list(batch[:200])
