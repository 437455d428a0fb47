"""A stationkeeping law of your own: LQR + integral gains designed with python-control
(`control.lqr`) on refuel's linearised receiver models, flown by the Python controller.

`refuel design receiver --allocation N --json` gives, at the paper's four design points, the
augmented model z' = A z + B du (z: the 13 design states and the x, y, z error integrals;
B on the case's active inputs) and the paper's Bryson weights Q, R. Here Q is the paper's
with the position and position-integral weights multiplied by POSITION_WEIGHT: a design that
holds position harder and lets attitude and effectors work more. The gains replace the
paper's in the same scheduled law (trims from the design's trim table, gains bilinear on the
four points, straight-flight gains made mirror-symmetric, left turns mirrored), which
`receiver_lqi.py` flies.

    .venv/bin/python python/examples/design_receiver.py --allocation 1 --out runs/designed-receiver-a1.json
    refuel run --scenario scenarios/paper-python-designed.toml      # receiver_lqi.py --law that file

Needs numpy and python-control (`pip install control`, in the venv of `scripts/setup.sh`);
importing python-control takes seconds, so the table is written first rather than designed
when the role starts.
"""

import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import receiver_lqi  # noqa: E402

# Multiplier of the paper's weights on x, y, z and on their error integrals.
POSITION_WEIGHT = 4.0
N_RIGID = 13


def design(doc, position_weight=POSITION_WEIGHT):
    """The law of `doc` (the design JSON) with gains from `control.lqr` under this file's
    weights; returns (law, largest closed-loop real part over the four points)."""
    import control
    import numpy as np

    law = json.loads(json.dumps(doc["law"]))  # a copy
    active = law["active_inputs"]
    mx, mu = law["mirror_x"], law["mirror_u"]
    n_u = len(mu)
    worst = -float("inf")
    for n, p in enumerate(doc["points"]):
        iv, ir = divmod(n, 2)
        a, b, q, r = (np.array(p[k]) for k in ("A", "B", "Q", "R"))
        q = q.copy()
        for i in (0, 1, 2, N_RIGID, N_RIGID + 1, N_RIGID + 2):
            q[i, i] *= position_weight
        k, _, _ = control.lqr(a, b, q, r)
        worst = max(worst, float(np.max(np.linalg.eigvals(a - b @ k).real)))
        kx = [[0.0] * N_RIGID for _ in range(n_u)]
        ki = [[0.0] * 3 for _ in range(n_u)]
        for j, row in enumerate(k):
            kx[active[j]] = [float(c) for c in row[:N_RIGID]]
            ki[active[j]] = [float(c) for c in row[N_RIGID:]]
        if ir == 0:
            # Straight flight: keep only the couplings the mirror leaves (EnvelopeLqi::new).
            my = law["mirror_y"]
            kx = [[c if mu[i] == mx[j] else 0.0 for j, c in enumerate(row)] for i, row in enumerate(kx)]
            ki = [[c if mu[i] == my[j] else 0.0 for j, c in enumerate(row)] for i, row in enumerate(ki)]
        law["kx"][iv][ir], law["ki"][iv][ir] = kx, ki
    law["designed_by"] = f"python-control lqr, paper weights with x, y, z and their integrals x{position_weight:g}"
    return law, worst


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--allocation", type=int, default=1, help="allocation case (default 1)")
    ap.add_argument("--out", help="write the law here (default: stdout)")
    ap.add_argument("--position-weight", type=float, default=POSITION_WEIGHT)
    args = ap.parse_args(argv)
    law, worst = design(receiver_lqi.design_json(args.allocation), args.position_weight)
    text = json.dumps({"law": law})
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, "w") as f:
            f.write(text)
    else:
        print(text)
    print(
        f"design_receiver: allocation {args.allocation}, {law['designed_by']}: "
        f"largest closed-loop real part over the four points {worst:.4f} 1/s",
        file=sys.stderr,
    )
    return 0 if worst < 0.0 else 1


if __name__ == "__main__":
    sys.exit(main())
