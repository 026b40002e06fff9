//! What the FMI layer needs from a model: value access by value reference,
//! initialization, one communication step, and (de)serialization. The FMI
//! layer knows a model only through this trait and its variable table.

use super::instance::Context;
use crate::variables::Variable;
use std::path::Path;

/// Why a model could not do what it was asked.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The step was not taken, the instance is intact (`fmi2Discard`).
    Discard(String),
    /// The request is invalid (`fmi2Error`).
    Error(String),
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure::Error(message)
    }
}

pub trait Model: Clone + Send + 'static {
    /// The GUID of the modelDescription.xml this binary implements.
    const GUID: &'static str;

    /// The variable table.
    fn variables() -> &'static [Variable];

    /// The variable with value reference `vr` (value references are unique
    /// across types here). Override with a table lookup for speed.
    fn variable(vr: u32) -> Option<&'static Variable> {
        Self::variables().iter().find(|v| v.vr == vr)
    }

    /// A new instance with every variable at its start value.
    fn instantiate(resources: Option<&Path>) -> Self;

    // The access functions get the table entry the FMI layer has already looked
    // up (by value reference, and checked for its type), so that a model does
    // not look it up again: they run for every value of every step.

    /// The value of a Real variable (any causality).
    fn get_real(&mut self, variable: &'static Variable) -> Result<f64, String>;

    /// The value of an Integer or Enumeration variable.
    fn get_integer(&mut self, variable: &'static Variable) -> Result<i32, String>;

    /// Sets a Real parameter or input. The FMI layer has checked the table's
    /// causality, variability, min and max, and that parameters are finite.
    fn set_real(
        &mut self,
        variable: &'static Variable,
        value: f64,
        cx: &mut Context,
    ) -> Result<(), String>;

    /// Sets an Integer or Enumeration parameter or input (checked as for Reals).
    fn set_integer(
        &mut self,
        variable: &'static Variable,
        value: i32,
        cx: &mut Context,
    ) -> Result<(), String>;

    /// Sets the first time derivative of a Real input (`canInterpolateInputs`;
    /// the FMI layer has checked that it is an input and the value finite).
    fn set_real_input_derivative(
        &mut self,
        variable: &'static Variable,
        value: f64,
    ) -> Result<(), String>;

    /// Checks the parameters and fixes them for the simulation.
    fn exit_initialization_mode(&mut self, cx: &mut Context) -> Result<(), String>;

    /// Advances from t to t + h.
    fn do_step(&mut self, t: f64, h: f64, cx: &mut Context) -> Result<(), Failure>;

    /// Appends the complete model state to `out`.
    fn serialize(&self, out: &mut Vec<u8>);

    /// Restores a state written by [`Model::serialize`] of this build.
    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String>;
}
