"""The largest difference between two records' CSV exports, per topic:

    python3 python/examples/record_difference.py RUN_A/record RUN_B/record
"""

import csv
import os
import sys


def main(a, b):
    for f in sorted(x for x in os.listdir(a) if x.endswith(".csv")):
        with open(os.path.join(a, f)) as fa, open(os.path.join(b, f)) as fb:
            ra, rb = list(csv.reader(fa)), list(csv.reader(fb))
        if ra == rb:
            print(f"{f}: identical")
            continue
        m, at = 0.0, ("-", "rows")
        if len(ra) != len(rb):
            print(f"{f}: {len(ra) - 1} rows against {len(rb) - 1}")
        for x, y in zip(ra[1:], rb[1:]):
            for j, (p, q) in enumerate(zip(x, y)):
                d = abs(float(p) - float(q))
                if d > m:
                    m, at = d, (x[0], ra[0][j])
        print(f"{f}: largest difference {m:.3e} (step {at[0]}, {at[1]})")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
