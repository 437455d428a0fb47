"""The damping controller of the FMU oscillator: force = -gain velocity. Stateless; its
samples are laid out from the scenario's [topics] tables."""

import sys

import lockstep


class Damping:
    def __init__(self, params):
        self.gain = float(params["gain"])

    def step(self, k, inputs, out):
        (state,) = inputs
        out.force = -self.gain * state.velocity

    def restore(self, last):
        pass


if __name__ == "__main__":
    sys.exit(lockstep.serve(Damping(lockstep.context()["params"])))
