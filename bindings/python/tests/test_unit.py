"""The Python package against the command line (tests/interop.rs runs these with pytest in
the venv scripts/interop-env makes; CHEBRDF_BIN is the chebrdf binary)."""

import json
import os
import subprocess
import threading

import numpy as np
import pytest

import chebrdf

BIN = os.environ.get("CHEBRDF_BIN", "chebrdf")

# Flags of `chebrdf sim` and the same configuration as keywords.
CONFIGS = [
    ([], {}),
    (["--unit", "explog", "--model", "phong"], {"unit": "explog", "model": "phong"}),
    (["--target-mhz", "40", "--w-out", "10"], {"target_mhz": 40, "w_out": 10}),
    (["--n-set", "8,32,128,512"], {"n_set": [8, 32, 128, 512]}),
    (["--arg", "cosine", "--rounding", "half-even"], {"arg": "cosine", "rounding": "half-even"}),
    (["--arg", "core"], {"arg": "core"}),
]


def cli(*args):
    return subprocess.run([BIN, *args], capture_output=True, text=True)


def dump(tmp_path, flags, count=20000):
    path = tmp_path / "dump.csv"
    r = cli("sim", "--count", str(count), "--seed", "7", "--dump", str(path), *flags)
    assert r.returncode == 0, r.stderr
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return data


@pytest.mark.parametrize("flags,config", CONFIGS)
def test_eval_float_is_sim_dump_bit_for_bit(tmp_path, flags, config):
    """`eval_float` on the dumped float inputs gives the dump's `out` column, every row, and
    `ideal` its `ideal` column; the batch on codes, one transaction at a time and the golden
    model agree."""
    d = dump(tmp_path, flags)
    unit = chebrdf.Unit(**config)
    vec = (d.shape[1] - 3) // 3
    exps = d[:, -3].astype(np.int64)
    arrays = [d[:, 3 * k : 3 * k + 3] for k in range(vec)] if vec else [d[:, 0]]
    out = unit.eval_float(*arrays, exps)
    assert out.dtype == np.uint16
    np.testing.assert_array_equal(out, d[:, -2].astype(np.uint16))
    np.testing.assert_array_equal(unit.ideal(*arrays, exps), d[:, -1])
    codes = unit.quantise(*arrays, exps)
    assert codes.shape == (len(d), len(unit.ports))
    np.testing.assert_array_equal(unit.eval(codes), out)
    np.testing.assert_array_equal(unit.golden(codes), out)
    np.testing.assert_array_equal(chebrdf.quantise(unit, *arrays, exps), codes)
    assert [unit.eval_one(list(r)) for r in codes[:300]] == list(out[:300])
    scalar = unit.with_kernel("scalar")
    np.testing.assert_array_equal(scalar.eval(codes), out)


def test_flags_and_one_transaction():
    unit = chebrdf.Unit()
    one = 1 << 18
    rows = np.array(
        [
            [0, 0, one, 0, 0, one, 8],  # d = 1: full scale
            [0, 0, one, 0, 0, -one, 8],  # back-facing
            [0, 0, one, 0, 0, one, 0],  # n = 0: outside the ROM
            [0, 0, one, one, 0, 0, 8],  # d = 0
        ]
    )
    codes, flags = unit.eval(rows, flags=True)
    assert list(codes) == [255, 0, 0, 0]
    assert flags[1] & chebrdf.FLAG_BACK and flags[2] & chebrdf.FLAG_N_BAD
    assert unit.eval_one(rows[0].tolist(), flags=True) == (255, 0)
    assert unit.eval_one([0, 0, one, 0, 0, one, 0], flags=True)[1] & chebrdf.FLAG_N_BAD


def test_errors_are_the_cli_messages():
    r = cli("sim", "--count", "1", "--w-x", "40")
    with pytest.raises(chebrdf.Error) as e:
        chebrdf.Unit(w_x=40)
    assert "error: " + str(e.value) == r.stderr.strip()
    r = cli("sim", "--count", "1", "--unit", "explog", "--n-set", "8,32")
    with pytest.raises(chebrdf.Error) as e:
        chebrdf.Unit(unit="explog", n_set=[8, 32])
    assert "error: " + str(e.value) == r.stderr.strip()
    with pytest.raises(chebrdf.Error, match="unknown field `w_xx`"):
        chebrdf.Unit(w_xx=3)
    unit = chebrdf.Unit()
    with pytest.raises(chebrdf.Error, match=r"in_n_x = 524288 is outside its format sQ1.18"):
        unit.eval(np.array([[1 << 19, 0, 0, 0, 0, 0, 1]]))
    with pytest.raises(chebrdf.Error, match="rows hold 7 ports"):
        unit.eval(np.zeros((3, 6), dtype=np.int64))
    with pytest.raises(chebrdf.Error, match=r"row 1, column `hz`: `2.5` is outside \[-2, 2\)"):
        unit.eval_float(np.zeros((2, 3)), np.array([[0, 0, 1], [0, 0, 2.5]]), np.array([8, 8]))
    with pytest.raises(TypeError, match=r"takes \(normals, halves, exponents\)"):
        unit.eval_float(np.zeros((2, 3)), np.array([8, 8]))
    with pytest.raises(chebrdf.Error, match="config file /nonexistent.json: cannot read it"):
        chebrdf.Unit.from_config("/nonexistent.json")


def test_from_config_file_and_manifest(tmp_path):
    cfg = tmp_path / "c.json"
    cfg.write_text(json.dumps({"unit": "explog", "w_out": 10}))
    a = chebrdf.Unit.from_config(str(cfg))
    vec = tmp_path / "vec"
    r = cli("export", "--count", "8", "--out", str(vec), "--config", str(cfg))
    assert r.returncode == 0, r.stderr
    b = chebrdf.Unit.from_config(str(vec / "manifest.json"))
    # An explog manifest lists the unit's five widths even where they were defaulted
    # (issue 23 point 7); everything the config file gave is the same.
    assert {k: b.config[k] for k in a.config} == a.config and b.config["w_out"] == 10
    explog_widths = {"log_segments", "log_frac", "p_frac", "exp_segments", "exp_frac"}
    assert set(b.config) - set(a.config) == explog_widths
    # params is the set's params.vh, but the line counts of the set.
    want = {}
    for line in (vec / "params.vh").read_text().splitlines():
        w = line.split()
        if w[:2] == ["localparam", "integer"]:
            want[w[2]] = int(w[4].rstrip(";"))
    for k in ("CYCLES", "SAMPLES", "OUTPUTS"):
        del want[k]
    assert b.params == want
    assert b.latency == want["LATENCY"] == 7 and b.interval == 1
    assert "CHEBRDF_EXPLOG" in b.defines


def test_batches_release_the_gil():
    """While one thread runs a large batch, another runs Python code (the GIL is released)."""
    unit = chebrdf.Unit()
    codes = np.tile(np.array([[0, 1000, 262000, 500, 0, 262100, 300]]), (3_000_000, 1))
    started = threading.Event()

    def work():
        started.set()
        unit.eval(codes)

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    spins = 0
    while t.is_alive():
        spins += 1
    t.join()
    assert spins > 1000, spins
