"""A damping controller for the oscillator: u = -gain x1. Stateless."""

import sys

import lockstep


class Damping:
    def __init__(self, params):
        self.gain = float(params["gain"])

    def step(self, k, inputs, out):
        (state,) = inputs
        out.u = -self.gain * state.x1

    def restore(self, last):
        pass


if __name__ == "__main__":
    sys.exit(lockstep.serve(Damping(lockstep.context()["params"])))
