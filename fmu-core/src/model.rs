//! What the FMI layer needs from a model: its table, value access by table
//! entry, initialization, the continuous-time equations (Model Exchange), one
//! communication step (Co-Simulation), and (de)serialization. The layer knows a
//! model only through this trait and its variable table.

use crate::access::Entry;
use crate::context::Context;
use crate::table::{Description, Variable};
use std::path::Path;

/// Why a model could not do what it was asked.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// Nothing was changed and the caller may try otherwise (`fmi2Discard`):
    /// a step not taken, a state or input a solver should step back from.
    Discard(String),
    /// The request is invalid (`fmi2Error`).
    Error(String),
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure::Error(message)
    }
}

/// What `fmi2NewDiscreteStates` reports (`fmi2EventInfo`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    /// The next time event, if the model has one.
    pub next_event_time: Option<f64>,
}

pub trait Model: Clone + Send + 'static {
    /// The GUID of the modelDescription.xml this binary implements.
    const GUID: &'static str;

    /// The variable table and everything else `modelDescription.xml` says.
    const DESCRIPTION: &'static Description;

    /// The resolved entry of value reference `vr` (the table `fmi2::build`
    /// generates), or `None` for an unknown one.
    fn access(vr: u32) -> Option<&'static Entry>;

    /// The table's entry of `vr` as it is stored, without the test of whether
    /// a variable has it: an unknown value reference within the table has
    /// [`Entry::UNKNOWN`], which every check refuses; `None` beyond the table.
    /// A Real set's gate ([`crate::real_set::RealGate`]) reads it, so that its
    /// one test also refuses the unknown. The default: [`Model::access`].
    #[inline(always)]
    fn table_entry(vr: u32) -> Option<&'static Entry> {
        Self::access(vr)
    }

    /// The table's declaration of an entry's variable.
    #[inline]
    fn variable(entry: &Entry) -> &'static Variable {
        &Self::DESCRIPTION.variables[usize::from(entry.index)]
    }

    /// A new instance with every variable at its start value, or why there
    /// cannot be one (naming the variable at fault): `fmi2Instantiate` logs
    /// it and returns NULL, `fmi2Reset` logs it and returns fmi2Error.
    fn instantiate(resources: Option<&Path>) -> Result<Self, String>;

    // The access functions get the entry the layer has already looked up and
    // checked (type, causality, state, range), so that a model does not look
    // it up again: they run for every value of every step.

    /// The value of a Real variable (any causality).
    fn get_real(&mut self, entry: &'static Entry) -> Result<f64, String>;

    /// The value of an Integer or Enumeration variable.
    fn get_integer(&mut self, entry: &'static Entry) -> Result<i32, String>;

    /// Sets a Real parameter or input, already checked against its entry.
    fn set_real(
        &mut self,
        entry: &'static Entry,
        value: f64,
        cx: &mut Context,
    ) -> Result<(), String>;

    /// Sets the first of `values`, the next values of one set call, that it
    /// can take as they are, for as long as it can; answers how many it set.
    /// Each is an input that takes every value, settable now (the layer has
    /// checked); the layer sets the one it stops at, and the rest, through
    /// [`Model::set_real`]. A model takes here the values its `set_real` would
    /// neither check further nor warn about, to do once per call what each of
    /// their sets would repeat; the default takes none.
    #[inline(always)]
    fn set_reals_fast<I>(&mut self, values: I) -> usize
    where
        I: Iterator<Item = (&'static Entry, f64)>,
    {
        let _ = values;
        0
    }

    /// Sets a continuous Real input to the value the layer continued it to
    /// between the values the master set (Model Exchange, `input_tracks`).
    /// The master did not set this value: a model that judges the values it is
    /// given (a warning about their range) judges them in `set_real` and
    /// should only take this one.
    fn continue_real(
        &mut self,
        entry: &'static Entry,
        value: f64,
        cx: &mut Context,
    ) -> Result<(), String> {
        self.set_real(entry, value, cx)
    }

    /// Sets an Integer or Enumeration parameter or input (checked as for Reals).
    fn set_integer(
        &mut self,
        entry: &'static Entry,
        value: i32,
        cx: &mut Context,
    ) -> Result<(), String>;

    /// Sets the first time derivative of a Real input for the next
    /// communication steps (Co-Simulation, `canInterpolateInputs`; the layer has
    /// checked that it is an input and the value finite).
    fn set_real_input_derivative(
        &mut self,
        entry: &'static Entry,
        value: f64,
    ) -> Result<(), String> {
        let _ = value;
        Err(format!(
            "{}: this model does not interpolate inputs",
            Self::variable(entry).name
        ))
    }

    /// Checks the parameters and fixes them for the simulation.
    fn exit_initialization_mode(&mut self, cx: &mut Context) -> Result<(), String>;

    /// Co-Simulation: advances from t to t + h.
    fn do_step(&mut self, t: f64, h: f64, cx: &mut Context) -> Result<(), Failure>;

    // Model Exchange. The slices have exactly as many elements as the table
    // declares continuous states or event indicators (the layer checks).

    /// The time of the next evaluations.
    fn set_time(&mut self, time: f64) {
        let _ = time;
    }

    /// The continuous states.
    fn continuous_states(&self, x: &mut [f64]) {
        let _ = x;
    }

    /// Takes new continuous states from the solver.
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), Failure> {
        let _ = x;
        Ok(())
    }

    /// The states' time derivatives at the present time, states and inputs.
    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), Failure> {
        let _ = dx;
        Ok(())
    }

    /// The event indicators at the present time, states and inputs.
    fn event_indicators(&mut self, z: &mut [f64]) -> Result<(), Failure> {
        let _ = z;
        Ok(())
    }

    /// A solver step has been accepted at `time` (for checks that need not run
    /// at every evaluation).
    fn completed_integrator_step(&mut self, time: f64, cx: &mut Context) {
        let _ = (time, cx);
    }

    /// Event Mode: updates the discrete states at `time`.
    fn new_discrete_states(&mut self, time: f64, cx: &mut Context) -> Result<EventInfo, Failure> {
        let _ = (time, cx);
        Ok(EventInfo::default())
    }

    /// Appends the complete model state to `out`.
    fn serialize(&self, out: &mut Vec<u8>);

    /// Restores a state written by [`Model::serialize`] of this build.
    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String>;
}
