"""A Van der Pol oscillator, x0' = x1, x1' = mu (1 - x0^2) x1 - x0 + u, explicit Euler at the
run's step. Its samples are laid out from the scenario's [topics] tables (no generated code)."""

import sys

import lockstep  # pip install ./bus/python (lockstep-bus)


class VanDerPol:
    def __init__(self, ctx):
        p = ctx["params"]
        self.mu, self.dt = float(p["mu"]), ctx["dt_s"]
        self.x0, self.x1 = float(p["x0"]), float(p["x1"])

    def publish(self, out):
        out.x0, out.x1 = self.x0, self.x1
        out.settled = abs(self.x0) < 0.05 and abs(self.x1) < 0.05

    def init(self, out):
        self.publish(out)

    def step(self, k, inputs, out):
        (control,) = inputs
        dx1 = self.mu * (1.0 - self.x0 * self.x0) * self.x1 - self.x0 + control.u
        self.x0, self.x1 = self.x0 + self.dt * self.x1, self.x1 + self.dt * dx1
        self.publish(out)

    def restore(self, last):
        self.x0, self.x1 = last.x0, last.x1


if __name__ == "__main__":
    sys.exit(lockstep.serve(VanDerPol(lockstep.context())))
