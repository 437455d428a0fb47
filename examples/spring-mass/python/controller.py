"""The example's PD controller in Python: the same arithmetic as the Rust `PdController`
(same operations in the same order), so its record is the Rust controller's bit for bit.

Started by the launcher for a role with `exec = ["python3", "python/controller.py"]`, with
the `python3` on PATH (one where `lockstep-bus` is installed: scripts/setup.sh makes `.venv/`).
"""

import sys

import lockstep  # the bus's package: pip install ./bus/python (lockstep-bus)
from spring_mass_schema import Force, MassState  # generated beside this file: `spring-mass schema python`


class Pd:
    """u = clamp(kp (r - x) - kd v, -u_max, u_max)."""

    def __init__(self, params):
        self.kp = float(params["kp"])
        self.kd = float(params["kd"])
        self.target = float(params["target_m"])
        self.max_force = float(params["max_force_n"])

    def step(self, k, inputs, out):
        (state,) = inputs
        u = self.kp * (self.target - state.pos_m) - self.kd * state.vel_mps
        out.force_n = min(max(u, -self.max_force), self.max_force)

    def restore(self, last):
        # Stateless: the last output is all there is.
        pass


if __name__ == "__main__":
    ctx = lockstep.context()
    sys.exit(lockstep.serve(Pd(ctx["params"]), inputs=(MassState,), output=Force))
