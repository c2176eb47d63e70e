#!/usr/bin/python3
"""Run cellguard-bench-rt's two-thread ring cases several times and compare cellguard with boost
run by run (paired), because on a shared VM the absolute figures move by several times between
runs while the two queues, interleaved within one run, see the same conditions.

usage: /usr/bin/python3 rt/tools/bench_pairs.py BUILD/tests/bench/cellguard-bench-rt [--runs N]
"""
import argparse
import json
import statistics
import subprocess
import sys

CASES = ["ring_throughput/%s/u64/real_time", "ring_throughput/%s/record64/real_time",
         "ring_roundtrip/%s/u64/real_time"]


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bench")
    ap.add_argument("--runs", type=int, default=6)
    ap.add_argument("--repetitions", type=int, default=4)
    a = ap.parse_args(argv)
    rows = {}
    for _ in range(a.runs):
        out = subprocess.run([a.bench, "--benchmark_filter=ring_(throughput|roundtrip)",
                              f"--benchmark_repetitions={a.repetitions}",
                              "--benchmark_enable_random_interleaving=true",
                              "--benchmark_report_aggregates_only=true", "--benchmark_format=json"],
                             check=True, capture_output=True, text=True).stdout
        for b in json.loads(out)["benchmarks"]:
            if b.get("aggregate_name") != "median":
                continue
            v = b.get("ns_per_record", b.get("rtt_ns"))
            if v is not None:
                rows.setdefault(b["run_name"], []).append(v * 1e9)  # counters are s per item
    for case in CASES:
        c, b = rows.get(case % "cellguard", []), rows.get(case % "boost", [])
        if not c or not b:
            continue
        r = [bb / cc for cc, bb in zip(c, b)]
        print(case % "*", "(ns per record / per round trip)")
        print("  cellguard:", " ".join(f"{x:.1f}" for x in c), f"  median {statistics.median(c):.1f}")
        print("  boost    :", " ".join(f"{x:.1f}" for x in b), f"  median {statistics.median(b):.1f}")
        print("  boost/cellguard per run:", " ".join(f"{x:.2f}" for x in r), f"  median {statistics.median(r):.2f}",
              "(> 1: cellguard faster)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
