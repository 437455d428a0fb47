//! A first service: a ball falling from 10 m, on the bus (`bus/README.md` walks through it).
use lockstep::cli::{App, NoVerbs};
use lockstep::{BuildContext, BuildError, Participant, Registry, StepError};

lockstep::topic! {
    /// The ball's height and speed, published at step k for step k + 1.
    pub struct Ball = "ball::Ball/v1/e72026f9fd72542f" {
        /// Height above the ground.
        height_m: f64 = "m",
        /// Vertical speed, up positive.
        speed_mps: f64 = "m/s",
    }
}

/// The falling ball: a plant (it publishes its next state, stamped k + 1).
struct Fall {
    dt_s: f64,
    h_m: f64,
    v_mps: f64,
}

impl Participant for Fall {
    type Input = ();
    type Output = Ball;
    const LEADS: bool = true;
    fn build(ctx: &BuildContext) -> Result<Self, BuildError> {
        Ok(Self {
            dt_s: ctx.dt_s,
            h_m: 10.0,
            v_mps: 0.0,
        })
    }
    fn init(&mut self, out: &mut Ball) -> Result<(), StepError> {
        out.height_m = self.h_m;
        Ok(())
    }
    fn step(&mut self, _k: u64, (): &(), out: &mut Ball) -> Result<(), StepError> {
        self.v_mps -= 9.81 * self.dt_s;
        self.h_m += self.v_mps * self.dt_s;
        (out.height_m, out.speed_mps) = (self.h_m, self.v_mps);
        Ok(())
    }
    fn restore(&mut self, last: &Ball) -> Result<(), StepError> {
        (self.h_m, self.v_mps) = (last.height_m, last.speed_mps);
        Ok(())
    }
}

fn main() -> std::process::ExitCode {
    let mut registry = Registry::new();
    registry.register::<Fall>("fall");
    App::new("ball", registry)
        .expect("a valid name")
        .main::<NoVerbs>()
}
