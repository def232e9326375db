"""Batch throughput of the Python package (a benchmark, not a test; docs/interop.md).

    .venv/bin/python bindings/python/bench/bench_eval.py [--count 10000000] [--runs 5]

Times `Unit().eval(codes)` on one batch of COUNT rows of port codes of the default
configuration (the port codes of random unit vectors near the highlight and log-uniform
exponents, quantised beforehand, untimed), on one thread: the batch runs on one core with
the GIL released. Prints the median, best and worst of RUNS runs in M samples/s, wall clock
and process CPU time (the CPU time is what the target, >= 50 M samples/s on one core, is
judged on when other work shares the machine).
"""

import argparse
import statistics
import time

import numpy as np

import chebrdf


def workload(unit, count, seed):
    """Unit normals and half vectors within ~0.3 rad of each other, exponents 1..1000."""
    rng = np.random.default_rng(seed)
    n = rng.normal(size=(count, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    h = n + 0.3 * rng.normal(size=(count, 3))
    h /= np.linalg.norm(h, axis=1, keepdims=True)
    e = np.exp(rng.uniform(0, np.log(1000), size=count)).astype(np.int64).clip(1, 1000)
    return unit.quantise(n, h, e)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=10_000_000)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--kernel", default="auto", help="auto, scalar, avx2, avx512")
    args = ap.parse_args()
    unit = chebrdf.Unit().with_kernel(args.kernel)
    codes = workload(unit, args.count, 1)
    wall, cpu = [], []
    for _ in range(args.runs):
        t0, c0 = time.perf_counter(), time.process_time()
        out = unit.eval(codes)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    assert out.shape == (args.count,)
    rate = lambda ts: [args.count / t / 1e6 for t in ts]
    for name, ts in (("wall", wall), ("cpu", cpu)):
        r = rate(ts)
        print(
            f"{name:>4}: median {statistics.median(r):7.1f} M samples/s "
            f"(best {max(r):.1f}, worst {min(r):.1f}; {args.runs} runs of {args.count} samples, "
            f"kernel {unit.kernel})"
        )


if __name__ == "__main__":
    main()
