"""The receiver's gain-scheduled LQR + integral stationkeeping controller (paper Sec. V) in
Python, serving the role `receiver-control` of a refuel run on the bus's C ABI.

It computes what refuel's Rust service `receiver-lqi` computes (services/src/physics/receiver.rs,
models/receiver/src/controller.rs, models/common/src/control/{envelope_lqi,trim_table,
mirror,filter}.rs), with plain Python floats, the same operations in the same order, so that
the run records the Rust controller's bytes:

    u = u_trim(V, psi_dot) - Kx(V, |psi_dot|)^M (x - x_trim) - Ki(V, |psi_dot|)^M z

- the trims bilinear on the design's trim table, the gains bilinear on the four design
  points (held at the grid's edge), a left turn (psi_dot < 0) the mirror image M_u K M_x;
- the position part of x - x_trim is xi - xi_ref (the reference replaces the trim position);
- z, the integrals of xi - xi_ref, advance by (xi - xi_ref) dt after the command;
- the schedule's yaw rate is the turn step through 1/(tau s + 1) (RK4, the paper's), or the
  tanker's commanded yaw rate (`schedule_signal = "tanker-command"`);
- held inputs of the allocation case have zero gain rows, so they stay at trim.

The law (gains, trim table, mirror, filter) is `refuel design receiver --allocation N --json`'s
`law`, from the binary beside the application's C ABI library, or the file given with
`--law FILE` (the same JSON, or one of `design_receiver.py`). Started by the launcher:

    [roles.receiver-control]
    exec = ["python3", "../python/examples/receiver_lqi.py"]
"""

import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))

import lockstep  # noqa: E402  the bus's package (pip install ./bus/python)
from refuel.schema import ReceiverControl, ReceiverState, Reference  # noqa: E402  refuel's (pip install ./python)

# A restored controller re-aligns its integrals if its first command jumps by more than this
# on an active input (BUMP_DETECT in services/src/physics/receiver.rs), or always when it
# replaces a controller of another allocation case.
BUMP_DETECT = 5e-3
# Parameters of the Rust service this controller understands (the rest it refuses).
SUPPORTED = {"allocation", "aircraft", "schedule", "schedule_signal", "feedforward"}


def refuel_exe():
    """The `refuel` binary: $REFUEL_EXE; else the one beside the C ABI library the launcher
    named (cargo puts the library beside the binary, or in `deps/` below it); else this
    checkout's release or debug build; else `refuel` on the PATH."""
    if os.environ.get("REFUEL_EXE"):
        return os.environ["REFUEL_EXE"]
    dirs = []
    lib = os.environ.get("LOCKSTEP_CDYLIB")
    if lib:
        d = os.path.dirname(os.path.abspath(lib))
        dirs += [d, os.path.dirname(d)]
    dirs += [os.path.join(ROOT, "target", "release"), os.path.join(ROOT, "target", "debug")]
    for d in dirs:
        cand = os.path.join(d, "refuel")
        if os.access(cand, os.X_OK):
            return cand
    return "refuel"


def design_json(allocation, aircraft=None):
    """`refuel design receiver --allocation N --json` (with `--aircraft FILE`), parsed."""
    cmd = [refuel_exe(), "design", "receiver", "--allocation", str(allocation), "--json"]
    if aircraft:
        cmd += ["--aircraft", aircraft]
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE)
    return json.loads(out.stdout)


def _clamp(x, lo, hi):
    # f64::clamp for non-NaN x.
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


def _locate(x, lo, hi, n):
    """Cell index and fraction of x on n even nodes over [lo, hi] (trim_table.rs `locate`)."""
    s = _clamp((x - lo) / (hi - lo) * float(n - 1), 0.0, float(n - 1))
    i = min(int(math.floor(s)), n - 2)
    return i, s - float(i)


def _sign(lateral):
    return [-1.0 if m else 1.0 for m in lateral]


class Law:
    """The envelope law of one allocation case (`law` of the design JSON)."""

    def __init__(self, law):
        self.allocation = int(law["allocation"])
        self.tau_s = float(law["schedule_filter_tau_s"])
        self.active = list(law["active_inputs"])
        g = law["grid"]
        self.grid_v = [float(v) for v in g["v_mps"]]
        self.grid_r = [float(r) for r in g["psi_dot_radps"]]
        # [(iv, ir)] in the order Rust sums them: iv outer, ir inner.
        self.kx = [law["kx"][iv][ir] for iv in range(2) for ir in range(2)]
        self.ki = [law["ki"][iv][ir] for iv in range(2) for ir in range(2)]
        t = law["trim_table"]
        self.t_v = [float(v) for v in t["airspeed_mps"]]
        self.t_nv = int(t["airspeed_nodes"])
        self.t_rmax = float(t["max_yaw_rate_radps"])
        self.t_nr = int(t["yaw_rate_nodes"])
        self.t_x, self.t_u = t["x"], t["u"]
        self.mx, self.mu, self.my = (_sign(law[k]) for k in ("mirror_x", "mirror_u", "mirror_y"))
        self.nx, self.nu, self.ny = len(self.mx), len(self.mu), len(self.my)
        self._key = None
        self._point = None

    def _trim(self, v, psi_dot):
        """TrimTable::at: bilinear on the nodes, a left turn mirrored."""
        i, s = _locate(v, self.t_v[0], self.t_v[1], self.t_nv)
        j, t = _locate(abs(psi_dot), 0.0, self.t_rmax, self.t_nr)
        n = self.t_nr
        k = i * n + j
        w = ((1.0 - s) * (1.0 - t), (1.0 - s) * t, s * (1.0 - t), s * t)
        x = [0.0] * self.nx
        u = [0.0] * self.nu
        for wi, ki in zip(w, (k, k + 1, k + n, k + n + 1)):
            xn, un = self.t_x[ki], self.t_u[ki]
            for e in range(self.nx):
                x[e] = x[e] + xn[e] * wi
            for e in range(self.nu):
                u[e] = u[e] + un[e] * wi
        if psi_dot < 0.0:
            x = [m * a for m, a in zip(self.mx, x)]
            u = [m * a for m, a in zip(self.mu, u)]
        return x, u

    def _gains(self, v, psi_dot):
        """Grid2::weights on |psi_dot|, the four gains summed, a left turn mirrored."""

        def frac(a, g):
            return _clamp((a - g[0]) / (g[1] - g[0]), 0.0, 1.0)

        s = frac(v, self.grid_v)
        t = frac(abs(psi_dot), self.grid_r)
        w = ((1.0 - s) * (1.0 - t), (1.0 - s) * t, s * (1.0 - t), s * t)
        kx = [[0.0] * self.nx for _ in range(self.nu)]
        ki = [[0.0] * self.ny for _ in range(self.nu)]
        for wij, kxij, kiij in zip(w, self.kx, self.ki):
            for r in range(self.nu):
                row, src = kx[r], kxij[r]
                for c in range(self.nx):
                    row[c] = row[c] + src[c] * wij
                row, src = ki[r], kiij[r]
                for c in range(self.ny):
                    row[c] = row[c] + src[c] * wij
        if psi_dot < 0.0:
            kx = [[(self.mu[r] * self.mx[c]) * kx[r][c] for c in range(self.nx)] for r in range(self.nu)]
            ki = [[(self.mu[r] * self.my[c]) * ki[r][c] for c in range(self.ny)] for r in range(self.nu)]
        return kx, ki

    def blend(self, v, psi_dot):
        """(x_trim, u_trim, Kx, Ki) at (v, psi_dot); the last one is kept (same inputs, same
        bits), so straight flight costs no interpolation."""
        key = (v, psi_dot)
        if key != self._key:
            x, u = self._trim(v, psi_dot)
            kx, ki = self._gains(v, psi_dot)
            self._key, self._point = key, (x, u, kx, ki)
        return self._point


class NumpyLaw(Law):
    """The same law vectorised with numpy (`--numpy`): the blends as weighted sums of arrays,
    the products by BLAS. Not bit-exact: numpy sums in its own order (pairwise, SIMD, maybe
    fused multiply-adds), so the record departs from the Rust controller's by rounding."""

    def __init__(self, law):
        import numpy as np

        super().__init__(law)
        self.np = np
        self.a_kx = np.array(self.kx)  # (4, nu, nx)
        self.a_ki = np.array(self.ki)
        self.a_x = np.array(self.t_x)
        self.a_u = np.array(self.t_u)
        self.m_x, self.m_u, self.m_y = (np.array(m) for m in (self.mx, self.mu, self.my))

    def blend(self, v, psi_dot):
        key = (v, psi_dot)
        if key != self._key:
            np = self.np
            i, s = _locate(v, self.t_v[0], self.t_v[1], self.t_nv)
            j, t = _locate(abs(psi_dot), 0.0, self.t_rmax, self.t_nr)
            n = self.t_nr
            k = i * n + j
            w = np.array([(1.0 - s) * (1.0 - t), (1.0 - s) * t, s * (1.0 - t), s * t])
            idx = [k, k + 1, k + n, k + n + 1]
            x, u = w @ self.a_x[idx], w @ self.a_u[idx]

            def frac(a, g):
                return _clamp((a - g[0]) / (g[1] - g[0]), 0.0, 1.0)

            s2, t2 = frac(v, self.grid_v), frac(abs(psi_dot), self.grid_r)
            wg = np.array([(1.0 - s2) * (1.0 - t2), (1.0 - s2) * t2, s2 * (1.0 - t2), s2 * t2])
            kx = np.tensordot(wg, self.a_kx, axes=1)
            ki = np.tensordot(wg, self.a_ki, axes=1)
            if psi_dot < 0.0:
                x, u = self.m_x * x, self.m_u * u
                kx = np.outer(self.m_u, self.m_x) * kx
                ki = np.outer(self.m_u, self.m_y) * ki
            self._key, self._point = key, (x, u, kx, ki)
        return self._point


def _matvec(m, v):
    """nalgebra's gemv: y_i = m_i0 v_0, then y_i = m_ij v_j + y_i column by column (a numpy
    matrix: its own product)."""
    if not isinstance(m, list):
        import numpy as np

        return (m @ np.asarray(v, dtype=float)).tolist()
    out = []
    for row in m:
        acc = row[0] * v[0]
        for j in range(1, len(v)):
            acc = row[j] * v[j] + acc
        out.append(acc)
    return out


def receiver_vector(s):
    """The 13 design states of a ReceiverState (services/src/physics/convert.rs)."""
    return [*s.xi_bt_m, s.airspeed_mps, s.beta_rad, s.alpha_rad, *s.euler_br_bt_rad, *s.omega_br_bt_radps, s.thrust_n]


class ReceiverLqi:
    """The participant: `step` reads x_k and the reference k, writes u_k and the state."""

    def __init__(self, params, law, dt_s):
        unknown = set(params) - SUPPORTED
        if unknown:
            raise ValueError(f"receiver_lqi.py: parameters {sorted(unknown)} are not implemented here")
        if params.get("schedule", "envelope") != "envelope":
            raise ValueError("receiver_lqi.py: only `schedule = \"envelope\"` is implemented here")
        if params.get("feedforward", "none") != "none":
            raise ValueError("receiver_lqi.py: the tanker-motion feedforward is not implemented here")
        if int(params["allocation"]) != law.allocation:
            raise ValueError(
                f"receiver_lqi.py: the law is allocation case {law.allocation}, the role asks for {params['allocation']}"
            )
        self.law = law
        self.dt = float(dt_s)
        self.command_signal = params.get("schedule_signal", "step-lag") == "tanker-command"
        self.z = [0.0, 0.0, 0.0]
        self.filt = 0.0
        self.bumpless_from = None

    def _sched(self, r):
        return r.tanker_airspeed_cmd_mps, (r.tanker_yaw_rate_cmd_radps if self.command_signal else r.yaw_rate_step_radps)

    def command(self, x, ref, v, sig, z):
        """ReceiverController::command: u = u_trim - Kx dx - Ki z."""
        s_yaw = sig if self.command_signal else self.filt
        x_trim, u_trim, kx, ki = self.law.blend(v, s_yaw)
        dx = [x[i] - x_trim[i] for i in range(len(x_trim))]
        for i in range(3):
            dx[i] = x[i] - ref[i]
        kdx = _matvec(kx, dx)
        kz = _matvec(ki, z)
        return [(u_trim[i] - kdx[i]) - kz[i] for i in range(len(u_trim))], ki

    def _lag_step(self, u, dt):
        """LagChain<1>::step: RK4 of (u - x) / tau with u held."""
        tau, x = self.law.tau_s, self.filt
        k1 = (u - x) / tau
        k2 = (u - (x + k1 * (0.5 * dt))) / tau
        k3 = (u - (x + k2 * (0.5 * dt))) / tau
        k4 = (u - (x + k3 * dt)) / tau
        self.filt = x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)

    def _realign(self, x, ref, v, sig):
        """After a restore: integrals whose first command matches the last applied one on
        the active inputs (least squares, services/src/physics/bumpless.rs), if needed."""
        u_last, always = self.bumpless_from
        self.bumpless_from = None
        u, _ = self.command(x, ref, v, sig, self.z)
        jump = max(abs(u[i] - u_last[i]) for i in self.law.active)
        if not (always or jump > BUMP_DETECT):
            return
        import numpy as np

        u0, ki = self.command(x, ref, v, sig, [0.0, 0.0, 0.0])
        a = np.zeros((len(u0), 3))
        b = np.zeros(len(u0))
        for i in self.law.active:
            a[i] = ki[i]
            b[i] = u0[i] - u_last[i]
        z, *_ = np.linalg.lstsq(a, b, rcond=None)
        self.z = [float(c) for c in z]

    def step(self, k, inputs, out):
        s, r = inputs
        x = receiver_vector(s)
        ref = list(r.xi_ref_bt_m)
        v, sig = self._sched(r)
        if self.bumpless_from is not None:
            self._realign(x, ref, v, sig)
        u, _ = self.command(x, ref, v, sig, self.z)
        self.z = [self.z[i] + (x[i] - ref[i]) * self.dt for i in range(3)]
        if self.command_signal:
            self.filt = sig
        else:
            self._lag_step(sig, self.dt)
        for i in range(5):
            out.deflection_cmd_rad[i] = u[i]
        out.throttle_cmd = u[5]
        for i in range(3):
            out.error_integral_m_s[i] = self.z[i]
        out.schedule_yaw_rate_radps = self.filt
        out.allocation = self.law.allocation

    def restore(self, last):
        self.z = list(last.error_integral_m_s)
        self.filt = last.schedule_yaw_rate_radps
        u_last = [*last.deflection_cmd_rad, last.throttle_cmd]
        self.bumpless_from = (u_last, last.allocation != self.law.allocation)


def participant(law_file=None, vectorised=False):
    """The controller of this process's role (`lockstep.context()`), flying the law of
    `law_file` (default: `refuel design receiver --json` for the role's parameters), with
    numpy if `vectorised` ([`NumpyLaw`])."""
    ctx = lockstep.context()
    params = ctx["params"]
    if law_file:
        with open(law_file) as f:
            doc = json.load(f)
    else:
        doc = design_json(int(params["allocation"]), params.get("aircraft"))
    law = (NumpyLaw if vectorised else Law)(doc.get("law", doc))
    return ReceiverLqi(params, law, ctx["dt_s"])


def serve(p):
    """Serves the role with participant `p` until the run ends; returns the exit code."""
    return lockstep.serve(p, inputs=(ReceiverState, Reference), output=ReceiverControl)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--law", help="the law as JSON (default: `refuel design receiver --json` for the role's allocation)")
    ap.add_argument("--numpy", action="store_true", help="the law vectorised with numpy (not bit-exact)")
    args = ap.parse_args(argv)
    return serve(participant(args.law, args.numpy))


if __name__ == "__main__":
    sys.exit(main())
