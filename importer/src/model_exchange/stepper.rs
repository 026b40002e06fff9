//! A Model Exchange FMU inside another master's macro steps (`harness cosim`): the same
//! event loop as [`super::simulate`], one grid interval per call, so that the master can
//! set the inputs between its macro steps.

use super::{begin, Advanced, Failure, Master, Run, Tolerances};
use crate::Instance;

/// The FMU's place on the grid and its solver between macro steps.
pub struct Stepper<'g> {
    run: Run<'g>,
    /// The grid point the FMU is at.
    k: usize,
}

/// Where and why the FMU ended the run (`terminateSimulation`).
pub type Terminated = Option<(f64, &'static str)>;

impl<'g> Stepper<'g> {
    /// After `fmi2ExitInitializationMode`: the initial event iteration, continuous-time
    /// mode, CVODE set up at the states over `grid` (as [`super::simulate`] sets it up;
    /// `sizes`: the numbers of continuous states and of event indicators).
    pub fn start<E>(
        instance: &mut Instance,
        grid: &'g [f64],
        tolerances: &Tolerances,
        sizes: (usize, usize),
    ) -> Result<Stepper<'g>, Failure<E>> {
        let mut run = begin(instance, grid, tolerances, sizes)?;
        run.stop_at_grid = true;
        Ok(Stepper { run, k: 0 })
    }

    /// The grid point the FMU is at.
    pub fn point(&self) -> usize {
        self.k
    }

    /// Integrates to the next grid point with `master`'s inputs (for the interval the
    /// FMU is in), handling the time, state and step events on the way; the FMU is then
    /// at that point, its outputs readable.
    pub fn advance<M: Master>(
        &mut self,
        instance: &mut Instance,
        master: &mut M,
    ) -> Result<Terminated, Failure<M::Error>> {
        let grid = self.run.grid;
        if self.k + 1 >= grid.len() {
            let time = grid[grid.len() - 1];
            let message = format!("no step after the last grid point, t = {time} s");
            return Err(Failure::Solver { time, message });
        }
        let k = self.k;
        match self.run.advance(instance, master, grid[k], k)? {
            Advanced::Reached(_) => {
                self.k += 1;
                Ok(None)
            }
            Advanced::Terminated(at, reason) => Ok(Some((at, reason))),
        }
    }

    /// An input event at the grid point the FMU is at: event mode, `master`'s
    /// [`Master::set_event_inputs`] for the point, the event iteration, and CVODE
    /// restarted from the states after it.
    pub fn input_event<M: Master>(
        &mut self,
        instance: &mut Instance,
        master: &mut M,
    ) -> Result<Terminated, Failure<M::Error>> {
        let time = self.run.grid[self.k];
        self.run.input_event = Some(self.k);
        if self.run.handle_event(instance, master, time)? {
            return Ok(Some((time, super::terminated_in_event_iteration(instance))));
        }
        Ok(None)
    }

    /// CVODE restarted at the grid point the FMU is at, from its states there: the
    /// master's inputs jump there (a restart keeps the solver's history from smearing
    /// the jump).
    pub fn restart<E>(&mut self) -> Result<(), Failure<E>> {
        let time = self.run.grid[self.k];
        self.run
            .cvode
            .restart(time, &self.run.x, None)
            .map_err(|message| Failure::Solver { time, message })
    }

    /// The time, state, step and input events handled so far, and CVODE's internal steps.
    pub fn counts(&self) -> (usize, i64) {
        (self.run.events, self.run.cvode.steps())
    }
}
