#!/usr/bin/python3
"""Render the skeltrack-depth frames to PNG, for annotating them and for checking annotations.

Usage: /usr/bin/python3 render_frames.py [DATA_DIR] [OUT_DIR] [--boxes ANNOTATIONS.json]
  DATA_DIR  default: $CELLGUARD_SHARED_DATA/skeltrack-depth or ../shared/data/skeltrack-depth
  OUT_DIR   default: ./kinect-frames
Each frame becomes OUT_DIR/<name>.png: depth in mm, colour-mapped over the frame's own range,
a 20-pixel grid with labelled ticks (to read box corners off), and with --boxes the annotated
head (yellow) and hand (magenta: left, cyan: right) boxes drawn on top.
"""
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.patches as patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    boxes = None
    if "--boxes" in argv:
        boxes = json.load(open(argv[argv.index("--boxes") + 1]))
        args = [a for a in args if a != argv[argv.index("--boxes") + 1]]
    here = os.path.dirname(os.path.abspath(__file__))
    default_data = os.path.join(os.environ.get("CELLGUARD_SHARED_DATA",
                                               os.path.join(here, "../../../../../shared/data")), "skeltrack-depth")
    data = args[0] if len(args) > 0 else default_data
    out = args[1] if len(args) > 1 else "kinect-frames"
    os.makedirs(out, exist_ok=True)
    ann = {}
    if boxes:
        ann = {f["file"]: f["persons"] for f in boxes["frames"]}
    for name in sorted(os.listdir(data)):
        if not name.startswith("depth-data-"):
            continue
        a = np.fromfile(os.path.join(data, name), dtype="<u2")
        if a.size != 640 * 480:
            print(name, "has", a.size, "pixels, skipped")
            continue
        a = a.reshape(480, 640)
        valid = a[a > 0]
        fig, ax = plt.subplots(figsize=(12.8, 9.6), dpi=100)
        ax.imshow(np.ma.masked_equal(a, 0), cmap="nipy_spectral", vmin=valid.min(), vmax=valid.max())
        ax.set_xticks(range(0, 641, 20))
        ax.set_yticks(range(0, 481, 20))
        ax.tick_params(labelsize=7)
        plt.xticks(rotation=90)
        ax.grid(True, color="k", alpha=0.35, lw=0.4)
        for person in ann.get(name, []):
            for key, colour in (("head", "yellow"), ("hand_left", "magenta"), ("hand_right", "cyan")):
                b = person.get(key)
                if b:
                    ax.add_patch(patches.Rectangle((b[0], b[1]), b[2] - b[0], b[3] - b[1],
                                                   fill=False, ec=colour, lw=1.5))
        ax.set_title("%s  (%d valid px, %d..%d mm)" % (name, valid.size, valid.min(), valid.max()))
        fig.tight_layout()
        fig.savefig(os.path.join(out, name + ".png"))
        plt.close(fig)
        print("wrote", os.path.join(out, name + ".png"))


if __name__ == "__main__":
    main(sys.argv)
