"""Benchmark: Problem.evaluate on 1000 rows with 2 threads against 1000 x one evaluation / 2.

    PYTHONPATH=build/python python3 tests/bench/bench_python_evaluate.py

One evaluation is the engine's: the median over 5 single-threaded calls on 200
rows, divided by 200. The batch is the median of 5 calls on 1000 rows with 2
threads (random gains around the paper's, set 2, pid-smc). Prints both and
their ratio; the target is a ratio <= 1.1 (the per-call overhead and the
threading lose no more than 10%).
"""
import statistics
import time

import numpy as np

import armtune


def main():
    p = armtune.Problem.paper_set(2)
    d = len(p.decision_names())
    start = np.array([np.log10(v) for v in (30, 12, 20, 32, 22, 30, 5)] + [0.3])
    rng = np.random.default_rng(1)
    x = start + rng.uniform(-0.1, 0.1, size=(1000, d))
    p.evaluate(x[:1])  # builds the objective once, as any first call does
    singles = []
    for _ in range(5):
        t0 = time.perf_counter()
        p.evaluate(x[:200], threads=1)
        singles.append((time.perf_counter() - t0) / 200)
    one = statistics.median(singles)
    batches = []
    for _ in range(5):
        t0 = time.perf_counter()
        p.evaluate(x, threads=2)
        batches.append(time.perf_counter() - t0)
    batch = statistics.median(batches)
    ideal = 1000 * one / 2
    print(f"one evaluation (200 rows on 1 thread, median of 5): {one * 1e3:.3f} ms")
    print(f"1000 rows, 2 threads (median of 5): {batch:.3f} s; 1000 x one / 2 = {ideal:.3f} s; ratio {batch / ideal:.3f}")


if __name__ == "__main__":
    main()
