//! In-process mode: the same steppers on iceoryx2's process-local transport, called in stage
//! order by direct calls. Its record is byte-identical to the multi-process one.

use crate::fault::Fault;
use crate::runtime::assemble::{build_recorder, build_role};
use crate::runtime::bus::BusIsolation;
use crate::runtime::registry::Registry;
use crate::runtime::stepper::Stepper;
use crate::scenario::Scenario;
use iceoryx2::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// Every stepper of a scenario, in stage order, the recorder last.
pub struct InProcessRun {
    steppers: Vec<(String, Box<dyn Stepper>)>,
    n_steps: u64,
}

impl InProcessRun {
    /// Builds every role and the recorder (all ports exist before anything is published).
    pub fn new(
        scenario: &Scenario,
        registry: &Registry,
        isolation: &BusIsolation,
        record_dir: &Path,
    ) -> Result<Self, String> {
        Self::with_transport::<local::Service>(scenario, registry, isolation, record_dir)
    }

    /// As [`InProcessRun::new`] on a chosen transport (`ipc::Service` runs the same calls over
    /// shared memory inside one process; used by the allocation test).
    pub fn with_transport<S: crate::runtime::registry::Transport + 'static>(
        scenario: &Scenario,
        registry: &Registry,
        isolation: &BusIsolation,
        record_dir: &Path,
    ) -> Result<Self, String> {
        let config = isolation.config()?;
        let mut steppers = Vec::new();
        for stage in &scenario.stages {
            for role in stage {
                steppers.push((
                    role.clone(),
                    build_role::<S>(scenario, registry, role, &config)?,
                ));
            }
        }
        steppers.push((
            "recorder".to_string(),
            build_recorder::<S>(scenario, registry, &config, record_dir)?,
        ));
        Ok(Self {
            steppers,
            n_steps: scenario.run.n_steps,
        })
    }

    /// Init phase.
    pub fn init(&mut self) -> Result<(), Fault> {
        for (role, s) in &mut self.steppers {
            s.init().map_err(|e| Fault::new(role, 0, e))?;
        }
        Ok(())
    }

    /// Step k of every role in stage order, then the recorder.
    pub fn step(&mut self, k: u64) -> Result<(), Fault> {
        for (role, s) in &mut self.steppers {
            s.step(k).map_err(|e| Fault::new(role, k, e))?;
        }
        Ok(())
    }

    /// End of run.
    pub fn stop(&mut self) -> Result<(), Fault> {
        for (role, s) in &mut self.steppers {
            s.stop(self.n_steps)
                .map_err(|e| Fault::new(role, self.n_steps, e))?;
        }
        Ok(())
    }

    /// Runs init, every step and stop; on a fault every stepper is aborted (record flushed).
    pub fn run(&mut self) -> Result<u64, Fault> {
        self.run_until(&AtomicBool::new(false))
    }

    /// As [`InProcessRun::run`], holding time at the next step boundary once `stop` is set
    /// (Ctrl-C); the record is flushed either way.
    pub fn run_until(&mut self, stop: &AtomicBool) -> Result<u64, Fault> {
        self.run_until_probed(stop, &mut |_| {})
    }

    /// As [`InProcessRun::run_until`], calling `probe(k)` at the start of every step k
    /// (pacing and progress, see [`crate::runtime::progress`]).
    pub fn run_until_probed(
        &mut self,
        stop: &AtomicBool,
        probe: &mut dyn FnMut(u64),
    ) -> Result<u64, Fault> {
        let result = self
            .init()
            .and_then(|()| {
                (0..self.n_steps).try_for_each(|k| {
                    if stop.load(Ordering::Relaxed) {
                        return Err(Fault::new(
                            "in-process",
                            k,
                            crate::fault::FaultKind::Interrupted,
                        ));
                    }
                    probe(k);
                    self.step(k)
                })
            })
            .and_then(|()| self.stop());
        if result.is_err() {
            self.steppers.iter_mut().for_each(|(_, s)| s.abort());
        }
        result.map(|()| self.n_steps)
    }
}
