"""Checks what Rerun makes of a record's scene channels: the .rrd that `rerun mcap convert`
wrote from record/run.mcap, read with rerun-sdk's chunk reader, holds Transform3D for the
three frames (world -> tanker, tanker -> receiver, tanker -> contact) at every step.

Usage: python check_rerun.py RUN_RRD STEPS   (prints one line per frame; exit 1 on a failure)."""

import sys

from rerun.chunk import RrdReader

FRAMES = {"/tf/tanker": ("world", "tanker"), "/tf/receiver": ("tanker", "receiver"), "/tf/contact": ("tanker", "contact")}


def main(rrd, steps):
    times = {t: set() for t in FRAMES}
    for chunk in RrdReader(rrd).stream():
        if chunk.entity_path not in FRAMES or chunk.is_static:
            continue
        d = chunk.to_record_batch().to_pydict()
        if "Transform3D:translation" not in d:
            continue
        want = FRAMES[chunk.entity_path]
        for t, parent, child, tr in zip(
            d["message_log_time"], d["Transform3D:parent_frame"], d["Transform3D:child_frame"], d["Transform3D:translation"]
        ):
            if (parent[0], child[0]) != want:
                print(f"FAIL: {chunk.entity_path}: {parent[0]} -> {child[0]}, not {want[0]} -> {want[1]}")
                sys.exit(1)
            if len(tr[0]) != 3:
                print(f"FAIL: {chunk.entity_path}: translation {tr}")
                sys.exit(1)
            times[chunk.entity_path].add(t)
    failed = False
    for topic, (parent, child) in FRAMES.items():
        n = len(times[topic])
        print(f"{child}: Transform3D at {n} steps ({parent} -> {child})")
        failed |= n != steps
    if failed:
        print(f"FAIL: not every one of the {steps} steps")
        sys.exit(1)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
