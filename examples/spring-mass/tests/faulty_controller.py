"""A PD controller that misbehaves on purpose at one step (the tests' foreign faults):

    python3 faulty_controller.py MODE STEP      MODE: raise | exit | hang | stamp | nan

Until STEP it is the example's controller (python/controller.py); at STEP it raises, exits
the process, hangs, overwrites its output's stamp, or publishes a NaN.
"""

import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "python"))
import controller  # noqa: E402  (the example's controller, beside its generated schema)

import lockstep  # noqa: E402
from spring_mass_schema import Force, MassState  # noqa: E402


class Faulty(controller.Pd):
    def __init__(self, params, mode, at):
        super().__init__(params)
        self.mode, self.at = mode, at

    def step(self, k, inputs, out):
        super().step(k, inputs, out)
        if k != self.at:
            return
        if self.mode == "raise":
            raise ValueError(f"injected failure at step {k}")
        if self.mode == "exit":
            os._exit(7)
        if self.mode == "hang":
            time.sleep(3600)
        if self.mode == "stamp":
            out.step = k + 5
        if self.mode == "nan":
            out.force_n = float("nan")


if __name__ == "__main__":
    mode, at = sys.argv[1], int(sys.argv[2])
    ctx = lockstep.context()
    sys.exit(lockstep.serve(Faulty(ctx["params"], mode, at), inputs=(MassState,), output=Force))
