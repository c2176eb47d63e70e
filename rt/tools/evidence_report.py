#!/usr/bin/python3
"""Turn a cellguard timing-evidence file (SR-12) into a Markdown summary and PNG plots.

usage: /usr/bin/python3 rt/tools/evidence_report.py EVIDENCE.json --out-dir DIR [--title T]
                        [--core-instructions CORE.json]

--core-instructions: the instruction count of one full core step measured by callgrind
(tests/bench/callgrind_core.sh ... OUT.json), put first in the summary: unlike the wall-clock
figures it is repeatable on any x86-64 host, so it is the evidence's anchor for core's cost.

Writes DIR/evidence.md, DIR/stages.png (one histogram per stage) and DIR/wakeup_latency.png
(histogram and exceedance curve of the wake-up latency). Quantiles are the upper edges of the
histogram buckets holding them, as written by the controller: conservative by up to 12.5 %.
Exit status: 0 written, 1 unreadable or not an evidence file, 2 bad arguments.
"""
import argparse
import json
import os
import sys

SCHEMA = "cellguard-timing-evidence/1"
STAGES = ["wakeup_latency", "read_inputs", "core_step", "handoff", "tick_total"]
STAGE_TITLES = {
    "wakeup_latency": "wake-up latency (actual wake - release)",
    "read_inputs": "read inputs + watchdogs",
    "core_step": "core step (fuse, track, danger, decide)",
    "handoff": "hand-off (outputs, record, log, status)",
    "tick_total": "whole tick (execution time)",
}


def cell(text):
    """A Markdown table cell: pipes escaped."""
    return str(text).replace("|", "\\|")


def us(ns):
    return "-" if ns is None else f"{ns / 1000.0:.1f}"


def stage_rows(stages, period_ns):
    rows = []
    for name in STAGES:
        s = stages.get(name)
        if not s:
            continue
        rows.append(
            f"| {name} | {s.get('count', 0)} | {us(s.get('min_ns'))} | {us(s.get('mean_ns'))} | "
            f"{us(s.get('p50_ns'))} | {us(s.get('p99_ns'))} | {us(s.get('p999_ns'))} | {us(s.get('max_ns'))} | "
            f"{s.get('max_at_tick', '-')} | {100.0 * (s.get('max_ns') or 0) / period_ns:.1f} % |"
        )
    return rows


def load_core_instructions(path):
    """The callgrind figure of tests/bench/callgrind_core.sh; ValueError when malformed."""
    with open(path, encoding="utf-8") as f:
        c = json.load(f)
    n = c.get("core_step_instructions") if isinstance(c, dict) else None
    if not isinstance(n, int) or isinstance(n, bool) or n <= 0:
        raise ValueError("no positive integer 'core_step_instructions'")
    return c


def markdown(ev, title, plots, core=None):
    t = ev.get("timing", {})
    period = t.get("period_ns", 1_000_000) or 1_000_000
    host = ev.get("host", {})
    loop = ev.get("loop", {})
    heap = t.get("heap", {})
    out = [f"# {title}", ""]
    if core is not None:
        out += ["## Core step cost (callgrind, repeatable)", "",
                f"**{core['core_step_instructions']:,} instructions** per full `Supervisor::step` "
                f"({core.get('scene', '?')}; {core.get('tool', 'callgrind')}, {core.get('steps', '?')} steps).", ""]
    rt_ok = ev.get("real_time", False)
    out.append(f"**Real-time run: {'yes' if rt_ok else 'NO'}**"
               f" (mode `{ev.get('realtime_mode', '?')}`, {'final' if ev.get('final') else 'interim'} document)")
    out.append("")
    if not rt_ok:
        out.append("Why not:")
        for r in ev.get("real_time_reasons", []):
            out.append(f"- {r}")
        out.append("")
    out += ["## Host", "",
            f"- kernel: `{host.get('kernel_release', '?')}` `{host.get('kernel_version', '?')}`;"
            f" PREEMPT_RT: {host.get('preempt_rt', '?')}",
            f"- CPUs online: {host.get('online_cpus', '?')}; isolated: `{host.get('isolated_cpus', '') or 'none'}`;"
            f" nohz_full: `{host.get('nohz_full_cpus', '') or 'none'}`",
            f"- governor (cpu0): {host.get('cpu0_governor', '?')}; clocksource: {host.get('clocksource', '?')}",
            f"- RT throttling: sched_rt_runtime_us = {host.get('sched_rt_runtime_us', '?')}",
            ""]
    checks = ev.get("realtime_checks", [])
    if checks:
        out += ["## Start-up checks", "", "| check | ok | detail |", "|---|---|---|"]
        for c in checks:
            out.append(f"| {cell(c.get('name'))} | {'yes' if c.get('ok') else 'NO'} | {cell(c.get('detail'))} |")
        out.append("")
    out += ["## Loop", "",
            f"- period: {period / 1e6:g} ms; ticks: {t.get('ticks', 0)} over {t.get('duration_s', 0):.3f} s",
            f"- deadline misses: {t.get('deadline_misses', 0)}; missed (skipped) periods: {t.get('missed_periods', 0)};"
            f" longest run of consecutive misses: {t.get('max_consecutive_misses', 0)}"
            f" (fault bound {t.get('overrun_fault_bound', '?')}); overrun faults: {t.get('overrun_faults', 0)}",
            f"- heap operations on the loop thread after start-up: {heap.get('allocations_on_loop_thread', '?')}"
            f" allocations, {heap.get('frees_on_loop_thread', '?')} frees (counted by {heap.get('mechanism', '?')};"
            f" strict: {heap.get('strict', '?')})",
            ""]
    out += ["## Stages (µs)", "",
            "| stage | count | min | mean | p50 | p99 | p99.9 | max | max at tick | max / period |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    out += stage_rows(t.get("stages", {}), period)
    out.append("")
    drops = loop.get("dropped", {})
    if drops:
        out += ["## Dropped records per ring", "", "| ring | dropped |", "|---|---|"]
        for k, v in drops.items():
            out.append(f"| {k} | {v} |")
        out.append("")
    rec = ev.get("record", {})
    if rec.get("path"):
        lr = loop.get("record", {})
        out += ["## Record log", "",
                f"- `{rec.get('path')}`: {rec.get('ticks_written', 0)} ticks, {rec.get('entries_written', 0)} entries,"
                f" {rec.get('bytes_written', 0)} bytes; write errors: {rec.get('write_errors', 0)}",
                f"- ticks not recorded (ring overflow, marked as gaps): {lr.get('ticks_lost', 0)} in {lr.get('gaps', 0)} gaps",
                ""]
    if "supervisor" in loop:
        out += ["## Supervisor", ""]
        out += [f"- {k}: {v}" for k, v in loop["supervisor"].items()]
        out += [f"- last mode: {loop.get('mode')}; reasons: {loop.get('reasons')}", ""]
    if plots:
        out += ["## Plots", ""] + [f"![{p}]({p})" for p in plots] + [""]
    return "\n".join(out)


def plot(ev, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    stages = ev.get("timing", {}).get("stages", {})
    period = ev.get("timing", {}).get("period_ns", 1_000_000)
    files = []
    fig, axes = plt.subplots(len(STAGES), 1, figsize=(8, 2.2 * len(STAGES)), constrained_layout=True)
    for ax, name in zip(axes, STAGES):
        s = stages.get(name, {})
        buckets = s.get("buckets", [])
        if buckets:
            lo = [max(b[0], 1) / 1000.0 for b in buckets]
            hi = [(b[1] if b[1] is not None else b[0] * 2) / 1000.0 for b in buckets]
            n = [b[2] for b in buckets]
            ax.bar(lo, n, width=[h - l for l, h in zip(lo, hi)], align="edge", color="tab:blue")
            ax.set_xscale("log")
            ax.set_yscale("log")
        ax.axvline(period / 1000.0, color="tab:red", linestyle="--", linewidth=1, label="period")
        ax.set_title(f"{STAGE_TITLES[name]}: max {us(s.get('max_ns'))} µs", fontsize=9)
        ax.set_xlabel("µs", fontsize=8)
        ax.set_ylabel("ticks", fontsize=8)
        ax.legend(fontsize=7)
    fig.savefig(os.path.join(out_dir, "stages.png"), dpi=100)
    plt.close(fig)
    files.append("stages.png")

    s = stages.get("wakeup_latency", {})
    buckets = s.get("buckets", [])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.5), constrained_layout=True)
    if buckets:
        total = sum(b[2] for b in buckets)
        lo = [max(b[0], 1) / 1000.0 for b in buckets]
        hi = [(b[1] if b[1] is not None else b[0] * 2) / 1000.0 for b in buckets]
        a1.bar(lo, [b[2] for b in buckets], width=[h - l for l, h in zip(lo, hi)], align="edge")
        a1.set_xscale("log")
        a1.set_yscale("log")
        acc, xs, ys = total, [], []
        for b, h in zip(buckets, hi):
            acc -= b[2]
            xs.append(h)
            ys.append(max(acc, 0.5) / total)
        a2.step(xs, ys, where="post")
        a2.set_xscale("log")
        a2.set_yscale("log")
    a1.set_title("wake-up latency histogram", fontsize=9)
    a1.set_xlabel("µs")
    a2.set_title("P(latency > x)", fontsize=9)
    a2.set_xlabel("µs")
    for a in (a1, a2):
        a.axvline(period / 1000.0, color="tab:red", linestyle="--", linewidth=1)
    fig.savefig(os.path.join(out_dir, "wakeup_latency.png"), dpi=100)
    plt.close(fig)
    files.append("wakeup_latency.png")
    return files


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("evidence")
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--title", default="cellguard timing evidence")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--core-instructions", default=None)
    a = ap.parse_args(argv)
    core = None
    if a.core_instructions:
        try:
            core = load_core_instructions(a.core_instructions)
        except (OSError, ValueError) as e:
            print(f"evidence_report: {a.core_instructions}: {e}", file=sys.stderr)
            return 1
    try:
        with open(a.evidence, encoding="utf-8") as f:
            ev = json.load(f)
    except (OSError, ValueError) as e:
        print(f"evidence_report: {a.evidence}: {e}", file=sys.stderr)
        return 1
    if not isinstance(ev, dict) or ev.get("schema") != SCHEMA:
        print(f"evidence_report: {a.evidence}: not a {SCHEMA} document", file=sys.stderr)
        return 1
    os.makedirs(a.out_dir, exist_ok=True)
    plots = [] if a.no_plots else plot(ev, a.out_dir)
    with open(os.path.join(a.out_dir, "evidence.md"), "w", encoding="utf-8") as f:
        f.write(markdown(ev, a.title, plots, core))
    print(os.path.join(a.out_dir, "evidence.md"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
