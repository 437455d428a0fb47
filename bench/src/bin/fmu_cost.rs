//! The per-step cost of an FMU role (issue 25, Show 5): the Van der Pol oscillator as an FMU
//! (lockstep-fmi's test model, `bus/fmi/tests/c/models.c`) against a Rust participant with
//! the same arithmetic (below: forward Euler at 1e-3 s, `round(dt / 1e-3)` steps a bus step),
//! each the plant of the same 2-process run under a Rust damping controller. The two records
//! are the same bytes (scripts/bench-fmu.sh checks it): the same arithmetic, in C behind FMI
//! and in Rust. Run by scripts/bench-fmu.sh: `fmu_cost run --scenario ...`, the bus's verbs.
use lockstep::{BuildContext, BuildError, Participant, Registry, StepError};
use serde::Deserialize;

lockstep::topic! {
    /// The oscillator's state after the step (stamped k + 1).
    pub struct Vdp = "bench::Vdp/v1/345d281329312e13" {
        /// Position.
        x0: f64 = "1",
        /// Velocity.
        x1: f64 = "1",
    }
}

lockstep::topic! {
    /// The controller's input u_k (stamped k).
    pub struct Control = "bench::Control/v1/0c274cbf16e14127" {
        /// Added to der(x1).
        u: f64 = "1",
    }
}

/// The FMU's internal step, s (models.c's DT).
const DT: f64 = 1e-3;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct VdpParams {
    mu: f64,
}

/// der(x0) = x1, der(x1) = mu (1 - x0^2) x1 - x0 + u, as models.c computes it.
struct VdpPlant {
    mu: f64,
    substeps: u64,
    x0: f64,
    x1: f64,
}

impl Participant for VdpPlant {
    type Input = (Control,);
    type Output = Vdp;
    const LEADS: bool = true;

    fn build(ctx: &BuildContext) -> Result<Self, BuildError> {
        let p: VdpParams = ctx.params()?;
        Ok(Self {
            mu: p.mu,
            substeps: (ctx.dt_s / DT).round() as u64,
            x0: 2.0,
            x1: 0.0,
        })
    }

    fn init(&mut self, out: &mut Vdp) -> Result<(), StepError> {
        (out.x0, out.x1) = (self.x0, self.x1);
        Ok(())
    }

    fn step(&mut self, _: u64, (c,): &(Control,), out: &mut Vdp) -> Result<(), StepError> {
        for _ in 0..self.substeps {
            let d0 = self.x1;
            let d1 = self.mu * (1.0 - self.x0 * self.x0) * self.x1 - self.x0 + c.u;
            self.x0 += DT * d0;
            self.x1 += DT * d1;
        }
        (out.x0, out.x1) = (self.x0, self.x1);
        Ok(())
    }

    fn restore(&mut self, last: &Vdp) -> Result<(), StepError> {
        (self.x0, self.x1) = (last.x0, last.x1);
        Ok(())
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct DampingParams {
    gain: f64,
}

/// u = -gain x1.
struct Damping(f64);

impl Participant for Damping {
    type Input = (Vdp,);
    type Output = Control;

    fn build(ctx: &BuildContext) -> Result<Self, BuildError> {
        Ok(Self(ctx.params::<DampingParams>()?.gain))
    }

    fn step(&mut self, _: u64, (s,): &(Vdp,), out: &mut Control) -> Result<(), StepError> {
        out.u = -self.0 * s.x1;
        Ok(())
    }

    fn restore(&mut self, _: &Control) -> Result<(), StepError> {
        Ok(())
    }
}

fn main() -> std::process::ExitCode {
    let mut r = Registry::new();
    r.register::<VdpPlant>("vdp-plant")
        .register::<Damping>("damping");
    lockstep::cli::App::new("fmu-cost", r)
        .expect("a valid namespace")
        .main::<lockstep::cli::NoVerbs>()
}
