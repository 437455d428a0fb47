"""The refuel package against a live run and then the same run finished.

Usage: python check_package.py RUN_DIR   (the run must be stepping, paced, when it starts)

1. live: `open_run(RUN_DIR).subscribe("receiver-state")` yields 50 samples, stamps
   increasing;
2. finished: `load_record(RUN_DIR)` holds every topic; its columns equal the CSV export bit
   for bit, and each sample seen live equals the record's sample of the same step.
"""

import csv
import struct
import sys
import time
from pathlib import Path

import numpy as np
import refuel


def bits(x):
    return struct.pack("<d", float(x))


def main(run_dir):
    run = refuel.open_run(run_dir)
    assert run.is_running(), "the run is not running"
    live = list(run.subscribe("receiver-state", count=50, timeout=60))
    steps = [s.step for s in live]
    assert len(live) == 50, f"{len(live)} live samples"
    assert all(a < b for a, b in zip(steps, steps[1:])), steps
    print(f"live: 50 samples of receiver-state, steps {steps[0]}..{steps[-1]}")
    end = time.monotonic() + 120
    while run.is_running() and time.monotonic() < end:
        time.sleep(0.1)
    assert not run.is_running(), "the run did not end"
    rec = refuel.load_record(run_dir)
    assert set(rec.topics) == set(run.topics), (rec.topics, list(run.topics))
    n = 0
    for topic in rec.topics:
        cols = rec.columns(topic)
        with open(Path(run_dir) / "record" / (topic.replace("/", "_") + ".csv"), newline="") as f:
            rows = list(csv.reader(f))
        header, rows = rows[0], rows[1:]
        assert list(cols) == header, (topic, list(cols), header)
        for j, name in enumerate(header):
            values = cols[name]
            assert len(values) == len(rows), (topic, name)
            for row, v in zip(rows, values):
                if np.issubdtype(values.dtype, np.integer):
                    assert int(row[j]) == int(v), (topic, name, row[j], v)
                else:
                    assert bits(float(row[j])) == bits(v), (topic, name, row[j], v)
                n += 1
    states = rec.arrays("receiver-state")
    for s in live:
        row = states[s.step]
        assert row["step"] == s.step
        for name, _ in type(s)._fields_:
            a, b = np.asarray(row[name]).ravel(), np.ctypeslib.as_array(getattr(s, name)).ravel() if hasattr(getattr(s, name), "_length_") else np.asarray([getattr(s, name)])
            assert [bits(x) for x in a] == [bits(x) for x in b], (s.step, name)
    print(f"finished: {len(rec.topics)} topics, {n} values equal to the CSV export, the 50 live samples equal to the record")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
