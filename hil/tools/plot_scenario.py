#!/usr/bin/python3
"""Plots of one HIL scenario run (cellguard-hil writes the inputs into DIR/<scenario>/).

  trajectory.png   TCP path in the X-Y plane with the obstacles' and people's footprints over
                   time (as the paper's Fig. 9d, 10d, 11d), start, target, hazard onset
  speed_mode.png   TCP speed, the programme's speed and the safety mode over time, faults marked
  latency.png      histogram of sensor capture -> override applied by the robot, per stream
  tracking.png     (tracking scenarios) truth, raw skeleton and Kalman estimate along the judged
                   axis, and their errors (as the paper's Fig. 7 and 8)
  timing/          the controller's timing evidence, through rt/tools/evidence_report.py

Usage: /usr/bin/python3 plot_scenario.py DIR/<scenario>... [--rt-tools=DIR] [--core-instructions=FILE]
Needs Debian's matplotlib (python3-matplotlib); headless (Agg backend).
"""
import concurrent.futures
import csv
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

MODES = ["normal", "replan", "ssm_reduced", "avoid_obstacle", "arm_deflect", "head_retreat", "hold",
         "protective_stop"]
MODE_COLOURS = {"normal": "#2ca02c", "replan": "#17becf", "ssm_reduced": "#bcbd22", "avoid_obstacle": "#ff7f0e",
                "arm_deflect": "#9467bd", "head_retreat": "#8c564b", "hold": "#e377c2",
                "protective_stop": "#d62728", "robot_stop": "#7f7f7f", "unknown": "#cccccc"}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def footprint_patches(prim, colour, alpha):
    t = prim["type"]
    if t in ("sphere", "cylinder"):
        c = prim["c"] if t == "sphere" else prim["base"]
        return [Circle((c[0], c[1]), prim["r"], color=colour, alpha=alpha, lw=0)]
    if t == "capsule":
        a, b, r = prim["a"], prim["b"], prim["r"]
        n = 6
        return [Circle((a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n), r, color=colour, alpha=alpha,
                       lw=0) for k in range(n + 1)]
    if t == "box":
        mn, mx = prim["min"], prim["max"]
        return [Rectangle((mn[0], mn[1]), mx[0] - mn[0], mx[1] - mn[1], color=colour, alpha=alpha, lw=0)]
    return []


def plot_trajectory(d, world, report, timeline):
    fig, ax = plt.subplots(figsize=(9.5, 7))
    frames = world["frames"]
    step = max(1, len(frames) // 25)
    patches = []
    for k, fr in enumerate(frames[::step]):
        alpha = 0.04 + 0.10 * k / max(1, len(frames[::step]) - 1)
        for prim in fr["primitives"]:
            if prim["c" if prim["type"] == "sphere" else "a" if prim["type"] == "capsule" else
                    "base" if prim["type"] == "cylinder" else "max"][2] < -0.05 and prim["type"] != "box":
                continue  # below the working plane
            owner = prim["tag"]["owner"]
            colour = "#1f77b4" if owner == "obstacle" else ("#d62728" if prim["tag"]["part"] == "head" else
                                                            "#9467bd" if prim["tag"]["part"] == "arm" else "#e7969c")
            patches.extend(footprint_patches(prim, colour, alpha))
    # One collection: adding thousands of patches one by one costs seconds.
    ax.add_collection(PatchCollection(patches, match_original=True))
    # Joint paths of the people (head and hands), thin lines.
    names = world.get("person_names", [])
    for i, name in enumerate(names):
        for joint, style in (("head", "-"), ("hand_right", "--"), ("hand_left", ":")):
            xs = [fr["people"][i][joint][0] for fr in frames if fr["people"][i] is not None]
            ys = [fr["people"][i][joint][1] for fr in frames if fr["people"][i] is not None]
            if xs:
                ax.plot(xs, ys, style, color="#d62728" if joint == "head" else "#9467bd", lw=0.8,
                        label=f"{name} {joint}")
    # TCP coloured by the applied mode.
    xs = [float(r["x_m"]) for r in timeline]
    ys = [float(r["y_m"]) for r in timeline]
    ms = [r["applied_mode"] for r in timeline]
    ax.plot(xs, ys, "-", color="black", lw=0.6, alpha=0.5)
    for m in MODE_COLOURS:
        px = [x for x, mm in zip(xs, ms) if mm == m]
        py = [y for y, mm in zip(ys, ms) if mm == m]
        if px:
            ax.scatter(px, py, s=4, color=MODE_COLOURS[m], label=f"TCP: {m}", zorder=3)
    rb = world["robot"]
    ax.plot(rb["start_m"][0], rb["start_m"][1], "ks", ms=8, label="start P")
    ax.plot(rb["target_m"][0], rb["target_m"][1], "k*", ms=12, label="target P'")
    # A square view around the path and everything that came near it.
    pts_x = xs + [rb["start_m"][0], rb["target_m"][0]]
    pts_y = ys + [rb["start_m"][1], rb["target_m"][1]]
    for fr in frames[::step]:
        for prim in fr["primitives"]:
            c = prim.get("c") or prim.get("a") or prim.get("base") or prim.get("min")
            if c[2] > -0.05:
                pts_x.append(c[0])
                pts_y.append(c[1])
    cx = 0.5 * (min(pts_x) + max(pts_x))
    cy = 0.5 * (min(pts_y) + max(pts_y))
    half = 0.5 * max(max(pts_x) - min(pts_x), max(pts_y) - min(pts_y)) + 0.2
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
    ax.set_aspect("equal")
    ax.set_xlabel("X_r [m]")
    ax.set_ylabel("Y_r [m]")
    verdict = report.get("verdict", "?")
    ms_ = report.get("min_separation_m")
    ax.set_title(f"{world['name']} ({world.get('reference') or 'cellguard'}): TCP trajectory\n"
                 f"verdict {verdict}, collisions {report.get('collisions')}, "
                 f"min separation {ms_:.3f} m" if isinstance(ms_, (int, float)) else f"{world['name']}")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), markerscale=2)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "trajectory.png"), dpi=110)
    plt.close(fig)


def plot_speed_mode(d, report, timeline):
    t = [float(r["t_s"]) for r in timeline]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    a1.plot(t, [float(r["speed_mps"]) for r in timeline], label="TCP speed")
    a1.plot(t, [float(r["planned_speed_mps"]) for r in timeline], "--", lw=0.8, label="programme speed (V_r)")
    a1.set_ylabel("m/s")
    a1.grid(True, lw=0.3)
    for f in report.get("faults", []):
        a1.axvline(f["t_s"], color="#d62728", lw=1)
        a1.text(f["t_s"], a1.get_ylim()[1] * 0.95, f["kind"] + (":" + f["stream"] if "stream" in f else ""),
                fontsize=7, color="#d62728", rotation=90, va="top")
    if isinstance(report.get("hazard_onset_s"), (int, float)):
        a1.axvline(report["hazard_onset_s"], color="#ff7f0e", lw=1, ls=":", label="hazard onset (truth)")
    a1.legend(fontsize=8)
    for key, y in (("controller_mode", 1.0), ("applied_mode", 0.0)):
        cols = [MODE_COLOURS.get(r[key], "#cccccc") for r in timeline]
        a2.scatter(t, [y] * len(t), c=cols, s=6, marker="s")
    a2.set_yticks([0.0, 1.0], ["applied by robot", "controller"])
    a2.set_ylim(-0.5, 1.5)
    a2.set_xlabel("scenario time [s]")
    handles = [plt.Line2D([], [], marker="s", ls="", color=c, label=m) for m, c in MODE_COLOURS.items()]
    a2.legend(handles=handles, fontsize=6, ncol=5, loc="upper center", bbox_to_anchor=(0.5, -0.45))
    a1.set_title(f"{report.get('scenario')}: speed and safety mode")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "speed_mode.png"), dpi=110)
    plt.close(fig)


def plot_latency(d, report, lat):
    fig, ax = plt.subplots(figsize=(7, 4))
    streams = sorted({r["stream"] for r in lat})
    for s in streams:
        v = [float(r["e2e_ms"]) for r in lat if r["stream"] == s]
        ax.hist(v, bins=60, alpha=0.6, label=f"{s} (n={len(v)})")
    e = report.get("e2e_latency_ms", {})
    if e.get("n"):
        ax.axvline(e["p99"], color="k", ls="--", lw=1, label=f"p99 {e['p99']:.2f} ms")
        ax.axvline(5.0, color="#d62728", ls=":", lw=1, label="target 5 ms")
    ax.set_xlabel("sensor capture -> override applied by the robot [ms]")
    ax.set_ylabel("records")
    ax.set_title(f"{report.get('scenario')}: end-to-end latency")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "latency.png"), dpi=110)
    plt.close(fig)


def plot_tracking(d, report, rows):
    joints = sorted({r["joint"] for r in rows})
    axis = "x"
    for c in report.get("checks", []):
        if c["name"].startswith("tracking:") and "axis " in c.get("detail", ""):
            axis = c["detail"].split("axis ")[-1].strip()[0]
    fig, axes = plt.subplots(len(joints), 2, figsize=(11, 3.2 * len(joints)), squeeze=False)
    for i, j in enumerate(joints):
        rr = [r for r in rows if r["joint"] == j]
        t = [float(r["t_s"]) for r in rr]
        tru = [float(r["truth_" + axis]) for r in rr]
        raw = [float(r["raw_" + axis]) for r in rr]
        kal = [float(r["kalman_" + axis]) if r["kalman_valid"] == "1" else float("nan") for r in rr]
        a = axes[i][0]
        a.plot(t, tru, "k-", lw=1.2, label="actual (scripted)")
        a.plot(t, raw, ".", ms=2.5, color="#1f77b4", label="skeleton (raw)")
        a.plot(t, kal, "-", lw=1, color="#d62728", label="Kalman (controller)")
        a.set_ylabel(f"{j} {axis.upper()}_r [m]")
        a.grid(True, lw=0.3)
        a.legend(fontsize=7)
        b = axes[i][1]
        b.plot(t, [1000 * abs(r - u) for r, u in zip(raw, tru)], ".", ms=2.5, color="#1f77b4", label="|raw - actual|")
        b.plot(t, [1000 * abs(k - u) for k, u in zip(kal, tru)], "-", lw=1, color="#d62728", label="|Kalman - actual|")
        b.axhline(50, color="k", ls=":", lw=1, label="50 mm")
        b.set_ylabel("error [mm]")
        b.grid(True, lw=0.3)
        tr = [x for x in report.get("tracking", []) if x["joint"] == j]
        if tr:
            b.set_title(f"RMSE raw {1000 * tr[0]['raw_rmse_axis_m']:.1f} mm, "
                        f"Kalman {1000 * tr[0]['kalman_rmse_axis_m']:.1f} mm", fontsize=9)
        b.legend(fontsize=7)
    axes[-1][0].set_xlabel("scenario time [s]")
    axes[-1][1].set_xlabel("scenario time [s]")
    fig.suptitle(f"{report.get('scenario')}: joint tracking ({report.get('kinect_path')} path)")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "tracking.png"), dpi=110)
    plt.close(fig)


def plot_dir(d, rt_tools, core_instructions=""):
    with open(os.path.join(d, "report.json")) as f:
        report = json.load(f)
    with open(os.path.join(d, "world.json")) as f:
        world = json.load(f)
    timeline = read_csv(os.path.join(d, "timeline.csv"))
    lat = read_csv(os.path.join(d, "latency.csv"))
    if timeline:
        plot_trajectory(d, world, report, timeline)
        plot_speed_mode(d, report, timeline)
    if lat:
        plot_latency(d, report, lat)
    if os.path.exists(os.path.join(d, "tracking.csv")):
        plot_tracking(d, report, read_csv(os.path.join(d, "tracking.csv")))
    ev = os.path.join(d, "evidence.json")
    if rt_tools and os.path.exists(os.path.join(rt_tools, "evidence_report.py")) and os.path.exists(ev):
        # rt's own report of the controller's timing evidence, imported once for all folders.
        if rt_tools not in sys.path:
            sys.path.insert(0, rt_tools)
        sys.dont_write_bytecode = True  # no __pycache__ in rt's source folder
        import evidence_report  # noqa: E402
        args = [ev, "--out-dir", os.path.join(d, "timing"), "--title",
                f"{report.get('scenario')}: controller timing evidence"]
        if core_instructions:
            args += ["--core-instructions", core_instructions]
        rc = evidence_report.main(args)
        if rc != 0:
            print(f"{d}: evidence_report.py failed ({rc})", file=sys.stderr)
            return 1
    return 0


def main():
    dirs = [a for a in sys.argv[1:] if not a.startswith("--")]
    rt_tools = ""
    core_instructions = ""
    for a in sys.argv[1:]:
        if a.startswith("--rt-tools="):
            rt_tools = a.split("=", 1)[1]
        elif a.startswith("--core-instructions="):
            core_instructions = a.split("=", 1)[1]
    if not dirs:
        print(__doc__)
        return 2
    # The folders are independent: one worker per core (the rig draws only after its timed runs).
    workers = max(1, min(len(dirs), os.cpu_count() or 1))
    if workers == 1:
        return max(plot_one(d, rt_tools, core_instructions) for d in dirs)
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        return max(pool.map(plot_one, dirs, [rt_tools] * len(dirs), [core_instructions] * len(dirs)))


def plot_one(d, rt_tools, core_instructions):
    try:
        return plot_dir(d, rt_tools, core_instructions)
    except Exception as e:  # one broken folder must not stop the others
        print(f"{d}: {type(e).__name__}: {e}", file=sys.stderr, flush=True)
        return 1


if __name__ == "__main__":
    sys.exit(main())
