"""The VanDerPol test FMU's arithmetic in Python (bus/fmi/tests/c/models.c: forward Euler at
the FMU's internal step of 1e-3 s, round(dt / 1e-3) of them a bus step), on the FMU role's
declared topics: a participant that can take the FMU's role over live from its last output
(x0 and x1 are the whole state) and record the FMU's bytes."""

import sys

import lockstep

DT = 1e-3


class VanDerPol:
    def __init__(self, ctx):
        self.mu = float(ctx["params"]["mu"])
        self.substeps = round(ctx["dt_s"] / DT)
        self.x0, self.x1 = 2.0, 0.0

    def init(self, out):
        out.x0, out.x1 = self.x0, self.x1

    def step(self, k, inputs, out):
        (control,) = inputs
        for _ in range(self.substeps):
            d0 = self.x1
            d1 = self.mu * (1 - self.x0 * self.x0) * self.x1 - self.x0 + control.u
            self.x0 += DT * d0
            self.x1 += DT * d1
        out.x0, out.x1 = self.x0, self.x1

    def restore(self, last):
        self.x0, self.x1 = last.x0, last.x1


if __name__ == "__main__":
    sys.exit(lockstep.serve(VanDerPol(lockstep.context())))
