//! The calls of each interface: Co-Simulation's step and its status queries, Model
//! Exchange's event and continuous-time calls, and the derivatives.

use super::{same_length, Instance, StepOutcome};
use crate::api::Api;
use crate::raw;
use crate::{ErrorStatus, FmiError, Status, Vr};

impl Instance<'_> {
    /// `fmi2SetRealInputDerivatives`: the `orders[i]`-th derivative of input `vrs[i]`.
    /// FMI 3.0 has no input derivatives: refused (3.0 descriptions never say
    /// `canInterpolateInputs`).
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[Vr],
        orders: &[i32],
        values: &[f64],
    ) -> Result<Status, FmiError> {
        const F: &str = "fmi2SetRealInputDerivatives";
        same_length(F, ("value references", vrs.len()), ("orders", orders.len()))?;
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        let f = match self.api() {
            Api::V2(f) => Self::cs2(f, F)?,
            Api::V3(_) => return Err(FmiError::not_called(F, "FMI 3.0 has no input derivatives")),
        };
        self.call(F, |c| {
            // SAFETY: all three arrays hold `vrs.len()` elements.
            unsafe {
                (f.fmi2SetRealInputDerivatives)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    orders.as_ptr(),
                    values.as_ptr(),
                )
            }
        })
    }

    /// `fmi2GetRealOutputDerivatives`/`fmi3GetOutputDerivatives`: the `orders[i]`-th
    /// derivative of output `vrs[i]`.
    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[Vr],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<Status, FmiError> {
        const F: &str = "fmi2GetRealOutputDerivatives";
        same_length(F, ("value references", vrs.len()), ("orders", orders.len()))?;
        same_length(F, ("value references", vrs.len()), ("values", values.len()))?;
        let (n, o, v) = (vrs.len(), orders.as_ptr(), values.as_mut_ptr());
        // SAFETY (both): all three arrays hold `n` elements; `values` is writable.
        match self.api() {
            Api::V2(f) => {
                let f = Self::cs2(f, F)?;
                self.call(F, |c| unsafe {
                    (f.fmi2GetRealOutputDerivatives)(c, vrs.as_ptr(), n, o, v)
                })
            }
            Api::V3(f) => {
                const F3: &str = "fmi3GetOutputDerivatives";
                let f = Self::cs3(f, F3)?;
                self.call(F3, |c| unsafe {
                    (f.fmi3GetOutputDerivatives)(c, vrs.as_ptr(), n, o, v, n)
                })
            }
        }
    }

    /// `fmi2GetDirectionalDerivative`/`fmi3GetDirectionalDerivative`:
    /// `dv_unknown = J · dv_known` for the given variables.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[Vr],
        knowns: &[Vr],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<Status, FmiError> {
        const F: &str = "fmi2GetDirectionalDerivative";
        same_length(F, ("knowns", knowns.len()), ("seed values", dv_known.len()))?;
        same_length(
            F,
            ("unknowns", unknowns.len()),
            ("results", dv_unknown.len()),
        )?;
        let (u, nu, k, nk) = (
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
        );
        let (seed, out) = (dv_known.as_ptr(), dv_unknown.as_mut_ptr());
        // SAFETY (both): each array holds as many elements as the count passed with it.
        match self.api() {
            Api::V2(f) => self.call(F, |c| unsafe {
                (f.common.fmi2GetDirectionalDerivative)(c, u, nu, k, nk, seed, out)
            }),
            Api::V3(f) => self.call("fmi3GetDirectionalDerivative", |c| unsafe {
                (f.common.fmi3GetDirectionalDerivative)(c, u, nu, k, nk, seed, nk, out, nu)
            }),
        }
    }

    /// `fmi2EnterEventMode`/`fmi3EnterEventMode` (Model Exchange).
    pub fn enter_event_mode(&mut self) -> Result<Status, FmiError> {
        // SAFETY (both): the component is live.
        match self.api() {
            Api::V2(f) => {
                let f = Self::me2(f, "fmi2EnterEventMode")?;
                self.call("fmi2EnterEventMode", |c| unsafe {
                    (f.fmi2EnterEventMode)(c)
                })
            }
            Api::V3(f) => {
                Self::me3(f, "fmi3EnterEventMode")?;
                self.call("fmi3EnterEventMode", |c| unsafe {
                    (f.common.fmi3EnterEventMode)(c)
                })
            }
        }
    }

    /// `fmi2NewDiscreteStates` (Model Exchange): one step of the event iteration; FMI 3.0's
    /// `fmi3UpdateDiscreteStates`, its out-arguments in the 2.0 event info.
    pub fn new_discrete_states(&mut self) -> Result<raw::Fmi2EventInfo, FmiError> {
        let mut info = raw::Fmi2EventInfo::default();
        match self.api() {
            Api::V2(f) => {
                const F: &str = "fmi2NewDiscreteStates";
                let f = Self::me2(f, F)?;
                // SAFETY: `info` is writable.
                self.call(F, |c| unsafe { (f.fmi2NewDiscreteStates)(c, &mut info) })?;
            }
            Api::V3(f) => {
                const F: &str = "fmi3UpdateDiscreteStates";
                Self::me3(f, F)?;
                let mut flags = [0u8; 5];
                let mut next = 0.0;
                let [a, b, d, e, g] = flags.each_mut().map(|p| p as *mut u8);
                // SAFETY: the five flags and `next` are writable.
                self.call(F, |c| unsafe {
                    (f.common.fmi3UpdateDiscreteStates)(c, a, b, d, e, g, &mut next)
                })?;
                let [need, terminate, nominals, values, defined] =
                    flags.map(|b| std::ffi::c_int::from(b != 0));
                info = raw::Fmi2EventInfo {
                    new_discrete_states_needed: need,
                    terminate_simulation: terminate,
                    nominals_of_continuous_states_changed: nominals,
                    values_of_continuous_states_changed: values,
                    next_event_time_defined: defined,
                    next_event_time: next,
                };
            }
        }
        Ok(info)
    }

    /// `fmi2EnterContinuousTimeMode`/`fmi3EnterContinuousTimeMode` (Model Exchange).
    pub fn enter_continuous_time_mode(&mut self) -> Result<Status, FmiError> {
        // SAFETY (both): the component is live.
        match self.api() {
            Api::V2(f) => {
                const F: &str = "fmi2EnterContinuousTimeMode";
                let f = Self::me2(f, F)?;
                self.call(F, |c| unsafe { (f.fmi2EnterContinuousTimeMode)(c) })
            }
            Api::V3(f) => {
                const F: &str = "fmi3EnterContinuousTimeMode";
                let f = Self::me3(f, F)?;
                self.call(F, |c| unsafe { (f.fmi3EnterContinuousTimeMode)(c) })
            }
        }
    }

    /// `fmi2CompletedIntegratorStep`/`fmi3CompletedIntegratorStep` (Model Exchange):
    /// (enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), FmiError> {
        match self.api() {
            Api::V2(f) => {
                const F: &str = "fmi2CompletedIntegratorStep";
                let f = Self::me2(f, F)?;
                let (mut event, mut terminate) = (raw::FMI2_FALSE, raw::FMI2_FALSE);
                // SAFETY: both outputs are writable.
                self.call(F, |c| unsafe {
                    (f.fmi2CompletedIntegratorStep)(c, raw::FMI2_TRUE, &mut event, &mut terminate)
                })?;
                Ok((event != raw::FMI2_FALSE, terminate != raw::FMI2_FALSE))
            }
            Api::V3(f) => {
                const F: &str = "fmi3CompletedIntegratorStep";
                let f = Self::me3(f, F)?;
                let (mut event, mut terminate) = (0u8, 0u8);
                // SAFETY: both outputs are writable.
                self.call(F, |c| unsafe {
                    (f.fmi3CompletedIntegratorStep)(c, true, &mut event, &mut terminate)
                })?;
                Ok((event != 0, terminate != 0))
            }
        }
    }

    /// `fmi2SetTime`/`fmi3SetTime` (Model Exchange).
    pub fn set_time(&mut self, time: f64) -> Result<Status, FmiError> {
        // SAFETY (both): plain values.
        match self.api() {
            Api::V2(f) => {
                let f = Self::me2(f, "fmi2SetTime")?;
                self.call("fmi2SetTime", |c| unsafe { (f.fmi2SetTime)(c, time) })
            }
            Api::V3(f) => {
                let f = Self::me3(f, "fmi3SetTime")?;
                self.call("fmi3SetTime", |c| unsafe { (f.fmi3SetTime)(c, time) })
            }
        }
    }

    /// `fmi2SetContinuousStates`/`fmi3SetContinuousStates` (Model Exchange).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<Status, FmiError> {
        let (p, n) = (x.as_ptr(), x.len());
        // SAFETY (both): `x` holds `n` elements.
        match self.api() {
            Api::V2(f) => {
                const F: &str = "fmi2SetContinuousStates";
                let f = Self::me2(f, F)?;
                self.call(F, |c| unsafe { (f.fmi2SetContinuousStates)(c, p, n) })
            }
            Api::V3(f) => {
                const F: &str = "fmi3SetContinuousStates";
                let f = Self::me3(f, F)?;
                self.call(F, |c| unsafe { (f.fmi3SetContinuousStates)(c, p, n) })
            }
        }
    }

    /// `fmi2GetContinuousStates`/`fmi3GetContinuousStates` (Model Exchange), into `x`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<Status, FmiError> {
        let (p, n) = (x.as_mut_ptr(), x.len());
        // SAFETY (both): `x` holds `n` writable elements.
        match self.api() {
            Api::V2(f) => {
                const F: &str = "fmi2GetContinuousStates";
                let f = Self::me2(f, F)?;
                self.call(F, |c| unsafe { (f.fmi2GetContinuousStates)(c, p, n) })
            }
            Api::V3(f) => {
                const F: &str = "fmi3GetContinuousStates";
                let f = Self::me3(f, F)?;
                self.call(F, |c| unsafe { (f.fmi3GetContinuousStates)(c, p, n) })
            }
        }
    }

    /// `fmi2GetDerivatives`/`fmi3GetContinuousStateDerivatives` (Model Exchange), into `dx`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<Status, FmiError> {
        let (p, n) = (dx.as_mut_ptr(), dx.len());
        // SAFETY (both): `dx` holds `n` writable elements.
        match self.api() {
            Api::V2(f) => {
                const F: &str = "fmi2GetDerivatives";
                let f = Self::me2(f, F)?;
                self.call(F, |c| unsafe { (f.fmi2GetDerivatives)(c, p, n) })
            }
            Api::V3(f) => {
                const F: &str = "fmi3GetContinuousStateDerivatives";
                let f = Self::me3(f, F)?;
                self.call(F, |c| unsafe {
                    (f.fmi3GetContinuousStateDerivatives)(c, p, n)
                })
            }
        }
    }

    /// `fmi2GetEventIndicators`/`fmi3GetEventIndicators` (Model Exchange), into `z`.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<Status, FmiError> {
        let (p, n) = (z.as_mut_ptr(), z.len());
        // SAFETY (both): `z` holds `n` writable elements.
        match self.api() {
            Api::V2(f) => {
                const F: &str = "fmi2GetEventIndicators";
                let f = Self::me2(f, F)?;
                self.call(F, |c| unsafe { (f.fmi2GetEventIndicators)(c, p, n) })
            }
            Api::V3(f) => {
                const F: &str = "fmi3GetEventIndicators";
                let f = Self::me3(f, F)?;
                self.call(F, |c| unsafe { (f.fmi3GetEventIndicators)(c, p, n) })
            }
        }
    }

    /// `fmi2GetNominalsOfContinuousStates`/`fmi3GetNominalsOfContinuousStates` (Model
    /// Exchange), into `nominals`.
    pub fn get_nominals_of_continuous_states(
        &mut self,
        nominals: &mut [f64],
    ) -> Result<Status, FmiError> {
        let (p, n) = (nominals.as_mut_ptr(), nominals.len());
        // SAFETY (both): `nominals` holds `n` writable elements.
        match self.api() {
            Api::V2(f) => {
                const F: &str = "fmi2GetNominalsOfContinuousStates";
                let f = Self::me2(f, F)?;
                self.call(F, |c| unsafe {
                    (f.fmi2GetNominalsOfContinuousStates)(c, p, n)
                })
            }
            Api::V3(f) => {
                const F: &str = "fmi3GetNominalsOfContinuousStates";
                let f = Self::me3(f, F)?;
                self.call(F, |c| unsafe {
                    (f.fmi3GetNominalsOfContinuousStates)(c, p, n)
                })
            }
        }
    }

    /// FMI 3.0's `fmi3GetNumberOfContinuousStates` and `fmi3GetNumberOfEventIndicators`
    /// (Model Exchange): the instance's own numbers; `None` for FMI 2.0, which has no such
    /// functions (its numbers are the description's).
    pub fn numbers_of_states_and_indicators(&mut self) -> Result<Option<(usize, usize)>, FmiError> {
        const STATES: &str = "fmi3GetNumberOfContinuousStates";
        const INDICATORS: &str = "fmi3GetNumberOfEventIndicators";
        let Api::V3(f) = self.api() else {
            return Ok(None);
        };
        let f = Self::me3(f, STATES)?;
        let (mut states, mut indicators) = (0, 0);
        // SAFETY (both): the out-argument is writable.
        self.call(STATES, |c| unsafe {
            (f.fmi3GetNumberOfContinuousStates)(c, &mut states)
        })?;
        self.call(INDICATORS, |c| unsafe {
            (f.fmi3GetNumberOfEventIndicators)(c, &mut indicators)
        })?;
        Ok(Some((states, indicators)))
    }

    /// `fmi2DoStep`/`fmi3DoStep` from communication point `t` with step `h`.
    ///
    /// `noSetFMUStatePriorToCurrentPoint` is false: a saved earlier state may still be set.
    /// FMI 3.0's out-arguments answer [`get_boolean_status_terminated`](Self::get_boolean_status_terminated),
    /// [`get_real_status_last_successful_time`](Self::get_real_status_last_successful_time)
    /// and [`step_requested_termination`](Self::step_requested_termination); an early
    /// return (which the importer does not allow at instantiation) is an error.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Status, FmiError> {
        let f = match self.api() {
            Api::V2(f) => {
                let f = Self::cs2(f, "fmi2DoStep")?;
                // SAFETY: plain values.
                return self.call("fmi2DoStep", |c| unsafe {
                    (f.fmi2DoStep)(c, t, h, raw::FMI2_FALSE)
                });
            }
            Api::V3(f) => Self::cs3(f, "fmi3DoStep")?,
        };
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, f64::NAN);
        // SAFETY: the four outputs are writable.
        let result = self.call("fmi3DoStep", |c| unsafe {
            (f.fmi3DoStep)(
                c,
                t,
                h,
                false,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        });
        self.step = StepOutcome {
            terminate: terminate != 0,
            last_successful_time: last,
        };
        if result.is_ok() && early != 0 {
            return Err(FmiError {
                function: "fmi3DoStep",
                status: ErrorStatus::Error,
                messages: vec![format!(
                    "the FMU returned early (lastSuccessfulTime = {last} s of the step to {} s), \
                     which the importer did not allow",
                    t + h
                )],
            });
        }
        result
    }

    /// Whether the last `fmi3DoStep` set `terminateSimulation` (the step itself succeeded:
    /// the FMU ends the simulation at its end). Always false for FMI 2.0, whose FMUs say so
    /// by discarding the step ([`get_boolean_status_terminated`](Self::get_boolean_status_terminated)).
    pub fn step_requested_termination(&self) -> bool {
        matches!(self.api(), Api::V3(_)) && self.step.terminate
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`: the end of the last successful step
    /// (3.0: the last `fmi3DoStep`'s `lastSuccessfulTime`).
    pub fn get_real_status_last_successful_time(&mut self) -> Result<f64, FmiError> {
        const F: &str = "fmi2GetRealStatus";
        let f = match self.api() {
            Api::V2(f) => Self::cs2(f, F)?,
            Api::V3(_) => return Ok(self.step.last_successful_time),
        };
        let mut time = f64::NAN;
        self.call(F, |c| {
            // SAFETY: `time` is a writable fmi2Real.
            unsafe { (f.fmi2GetRealStatus)(c, raw::FMI2_LAST_SUCCESSFUL_TIME, &mut time) }
        })?;
        Ok(time)
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: whether the FMU wants the simulation to end
    /// (3.0: the last `fmi3DoStep`'s `terminateSimulation`).
    pub fn get_boolean_status_terminated(&mut self) -> Result<bool, FmiError> {
        const F: &str = "fmi2GetBooleanStatus";
        let f = match self.api() {
            Api::V2(f) => Self::cs2(f, F)?,
            Api::V3(_) => return Ok(self.step.terminate),
        };
        let mut terminated = raw::FMI2_FALSE;
        self.call(F, |c| {
            // SAFETY: `terminated` is a writable fmi2Boolean.
            unsafe { (f.fmi2GetBooleanStatus)(c, raw::FMI2_TERMINATED, &mut terminated) }
        })?;
        Ok(terminated != raw::FMI2_FALSE)
    }
}
