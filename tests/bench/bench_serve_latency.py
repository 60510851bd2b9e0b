#!/usr/bin/python3
"""Benchmark: armtune serve, from a slider change to the redrawn charts,
measured in the browser.

    /usr/bin/python3 tests/bench/bench_serve_latency.py build/armtune [--changes 50]

For set 2 and the PUMA 560 (the page's default controller, PID-SMC), in turn
in one run: a server, a headless Chromium (Debian's, software rendering), the
first gain's slider moved by one key press at a time, `--changes` times. The
page measures each change itself, from the slider's input event to the
redrawn charts and metrics table (performance.now()). Prints the median, min
and max per problem beside the goal (100 ms on set 2, 300 ms on the PUMA 560)
and their ratio; the goals are reported, not asserted (a loaded machine makes
a slow run, not a wrong one).
"""
import os
import signal
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "serve"))
import serve_page  # noqa: E402

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CASES = [("set 2", ["--set", "2"], 100.0), ("PUMA 560", ["--problem", os.path.join(SOURCE, "problems/puma560.toml")], 300.0)]


def main():
    armtune = os.path.abspath(sys.argv[1])
    changes = int(sys.argv[sys.argv.index("--changes") + 1]) if "--changes" in sys.argv else 50
    rows = []
    with tempfile.TemporaryDirectory(prefix="armtune-serve-bench-") as work:
        for name, args, goal in CASES:
            proc, url = serve_page.start_server(armtune, work, args)
            driver = serve_page.chromium(work)
            try:
                wait = serve_page.open_page(driver, url)
                ms = serve_page.slider_latencies(driver, wait, changes)
            finally:
                driver.quit()
                proc.send_signal(signal.SIGINT)
                proc.wait(timeout=30)
            med = statistics.median(ms)
            rows.append((name, med, min(ms), max(ms), len(ms), goal))
    print(f"| problem | median | min | max | changes | goal | median / goal |")
    print(f"|---|---|---|---|---|---|---|")
    for name, med, lo, hi, n, goal in rows:
        print(f"| {name} | {med:.1f} ms | {lo:.1f} ms | {hi:.1f} ms | {n} | {goal:.0f} ms | {med / goal:.2f} |")


main()
