//! The FMI 3.0 state machines of Model Exchange (§3.2) and Co-Simulation
//! (§4.2) as data: the states, and for every API function the interface it
//! belongs to and the states in which it may be called. The masks follow the
//! Reference FMUs' `fmi3Functions.c`, less the states this layer never enters
//! (Configuration and Reconfiguration Mode: no structural parameters;
//! Clock Activation and Intermediate Update Mode: no clocks, no intermediate
//! update), plus the Error and Fatal states an fmi3Error or fmi3Fatal leaves.

use fmu_core::access::Settable;

/// The interface an instance was created for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl Interface {
    pub fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "Co-Simulation",
        }
    }
}

/// An instance's state, as one bit each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    /// Model Exchange (Co-Simulation only with `eventModeUsed`, which this
    /// layer refuses: hasEventMode = false).
    EventMode = 1 << 2,
    /// Model Exchange: the solver integrates, relations frozen.
    ContinuousTimeMode = 1 << 3,
    /// Co-Simulation: between communication points.
    StepMode = 1 << 4,
    /// Co-Simulation: after a step answered fmi3Discard.
    StepDiscarded = 1 << 5,
    Terminated = 1 << 6,
    Error = 1 << 7,
    Fatal = 1 << 8,
}

impl State {
    pub const ALL: [State; 9] = [
        State::Instantiated,
        State::InitializationMode,
        State::EventMode,
        State::ContinuousTimeMode,
        State::StepMode,
        State::StepDiscarded,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::EventMode => "EventMode",
            State::ContinuousTimeMode => "ContinuousTimeMode",
            State::StepMode => "StepMode",
            State::StepDiscarded => "StepDiscarded",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }

    /// The interface whose state machine has this state (`None`: both have it).
    pub fn interface(self) -> Option<Interface> {
        match self {
            State::EventMode | State::ContinuousTimeMode => Some(Interface::ModelExchange),
            State::StepMode | State::StepDiscarded => Some(Interface::CoSimulation),
            _ => None,
        }
    }

    /// The state `fmi3ExitInitializationMode` leads to.
    pub fn after_initialization(interface: Interface) -> State {
        match interface {
            Interface::ModelExchange => State::EventMode,
            Interface::CoSimulation => State::StepMode,
        }
    }
}

fmu_core::state_set!(State);

use State::*;

/// Every state but Fatal.
const ALIVE: States = States::of(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepMode,
    StepDiscarded,
    Terminated,
    Error,
]);
/// Where values can be read (`MASK_fmi3GetFloat64`; and after a discarded
/// step or an error, to see why).
const READABLE: States = ALIVE;
/// Where Float64 inputs can be set (`MASK_fmi3SetFloat64`: continuous
/// inputs also in Continuous-Time Mode).
pub const FLOAT_WRITABLE: States = States::of(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepMode,
    Terminated,
]);
/// Where integer variables can be set (`MASK_fmi3SetInt32`: not while integrating).
const DISCRETE_WRITABLE: States = States::of(&[
    Instantiated,
    InitializationMode,
    EventMode,
    StepMode,
    Terminated,
]);
/// Where fixed parameters can be set.
pub const BEFORE_INITIALIZED: States = States::of(&[Instantiated, InitializationMode]);
/// Where a Model Exchange solver may read the states, derivatives and indicators.
const SOLVER_READABLE: States = States::of(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);

/// The states in which `fmi3Set*` may set a variable of `settable` with the
/// function whose mask is `mask`.
#[inline(always)]
pub const fn settable_states(settable: Settable, mask: States) -> States {
    match settable {
        Settable::Never => States::NONE,
        Settable::BeforeInitialized => BEFORE_INITIALIZED,
        Settable::Writable => mask,
    }
}

fmu_core::function_list! {
    "The FMI 3.0 functions that take an instance.",
    SetDebugLogging => "fmi3SetDebugLogging",
    FreeInstance => "fmi3FreeInstance",
    EnterInitializationMode => "fmi3EnterInitializationMode",
    ExitInitializationMode => "fmi3ExitInitializationMode",
    EnterEventMode => "fmi3EnterEventMode",
    Terminate => "fmi3Terminate",
    Reset => "fmi3Reset",
    GetFloat64 => "fmi3GetFloat64",
    GetInt32 => "fmi3GetInt32",
    GetInt64 => "fmi3GetInt64",
    SetFloat64 => "fmi3SetFloat64",
    SetInt32 => "fmi3SetInt32",
    SetInt64 => "fmi3SetInt64",
    // getters and setters of the types the FMU has no variable of (Float32,
    // Int8, …, Binary; each export names its own function in messages)
    GetOtherType => "fmi3Get<type>",
    SetOtherType => "fmi3Set<type>",
    // clocks, intervals, shifts, configuration mode, partitions, dependencies
    Unsupported => "fmi3<unsupported>",
    GetFmuState => "fmi3GetFMUState",
    SetFmuState => "fmi3SetFMUState",
    FreeFmuState => "fmi3FreeFMUState",
    SerializedFmuStateSize => "fmi3SerializedFMUStateSize",
    SerializeFmuState => "fmi3SerializeFMUState",
    DeserializeFmuState => "fmi3DeserializeFMUState",
    GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
    GetAdjointDerivative => "fmi3GetAdjointDerivative",
    EvaluateDiscreteStates => "fmi3EvaluateDiscreteStates",
    UpdateDiscreteStates => "fmi3UpdateDiscreteStates",
    GetNumberOfContinuousStates => "fmi3GetNumberOfContinuousStates",
    GetNumberOfEventIndicators => "fmi3GetNumberOfEventIndicators",
    // Model Exchange
    EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode",
    CompletedIntegratorStep => "fmi3CompletedIntegratorStep",
    SetTime => "fmi3SetTime",
    SetContinuousStates => "fmi3SetContinuousStates",
    GetContinuousStateDerivatives => "fmi3GetContinuousStateDerivatives",
    GetEventIndicators => "fmi3GetEventIndicators",
    GetContinuousStates => "fmi3GetContinuousStates",
    GetNominalsOfContinuousStates => "fmi3GetNominalsOfContinuousStates",
    // Co-Simulation
    EnterStepMode => "fmi3EnterStepMode",
    GetOutputDerivatives => "fmi3GetOutputDerivatives",
    DoStep => "fmi3DoStep",
}

impl Function {
    /// The interface the function belongs to (`None`: both).
    pub fn interface(self) -> Option<Interface> {
        use Function::*;
        match self {
            EnterContinuousTimeMode
            | CompletedIntegratorStep
            | SetTime
            | SetContinuousStates
            | GetContinuousStateDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            EnterStepMode | GetOutputDerivatives | DoStep => Some(Interface::CoSimulation),
            _ => None,
        }
    }

    /// The states in which the standard allows the call. `fmi3FreeInstance`
    /// is accepted in every state, Fatal included, so that a host can always
    /// release the memory.
    #[inline(always)]
    pub fn allowed(self) -> States {
        use Function::*;
        match self {
            FreeInstance => States(ALIVE.0 | Fatal as u16),
            SetDebugLogging | Reset | GetNumberOfContinuousStates | GetNumberOfEventIndicators => {
                ALIVE
            }
            EnterInitializationMode => States::of(&[Instantiated]),
            ExitInitializationMode => States::of(&[InitializationMode]),
            // (Co-Simulation's Event Mode needs eventModeUsed: refused at instantiation)
            EnterEventMode => States::of(&[ContinuousTimeMode]),
            Terminate => States::of(&[EventMode, ContinuousTimeMode, StepMode, StepDiscarded]),
            GetFloat64 | GetInt32 | GetInt64 | GetOtherType => READABLE,
            SetFloat64 => FLOAT_WRITABLE,
            SetInt32 | SetInt64 | SetOtherType => DISCRETE_WRITABLE,
            Unsupported
            | GetFmuState
            | SetFmuState
            | FreeFmuState
            | SerializedFmuStateSize
            | SerializeFmuState
            | DeserializeFmuState => ALIVE,
            GetDirectionalDerivative | GetAdjointDerivative => States::of(&[
                InitializationMode,
                StepMode,
                EventMode,
                ContinuousTimeMode,
                Terminated,
            ]),
            EvaluateDiscreteStates | UpdateDiscreteStates => States::of(&[EventMode]),
            EnterContinuousTimeMode => States::of(&[EventMode]),
            CompletedIntegratorStep | SetContinuousStates => States::of(&[ContinuousTimeMode]),
            SetTime => States::of(&[EventMode, ContinuousTimeMode]),
            GetContinuousStateDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates => SOLVER_READABLE,
            // (only from Co-Simulation's Event Mode: refused at instantiation)
            EnterStepMode => States::NONE,
            GetOutputDerivatives => States::of(&[StepMode, StepDiscarded, Terminated, Error]),
            DoStep => States::of(&[StepMode]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_follow_the_reference_fmus() {
        assert!(Function::DoStep.allowed().contains(StepMode));
        assert!(!Function::DoStep.allowed().contains(InitializationMode));
        assert!(!Function::DoStep.allowed().contains(StepDiscarded));
        // 3.0 (unlike 2.0) reads values in Instantiated
        assert!(Function::GetFloat64.allowed().contains(Instantiated));
        assert!(Function::SetFloat64.allowed().contains(ContinuousTimeMode));
        assert!(!Function::SetInt32.allowed().contains(ContinuousTimeMode));
        assert!(!Function::Reset.allowed().contains(Fatal));
        assert!(Function::FreeInstance.allowed().contains(Fatal));
        assert!(!Function::SetContinuousStates.allowed().contains(EventMode));
        assert!(!Function::UpdateDiscreteStates
            .allowed()
            .contains(ContinuousTimeMode));
        assert_eq!(Function::EnterStepMode.allowed(), States::NONE);
        assert!(!Function::EnterEventMode.allowed().contains(StepMode));
    }

    #[test]
    fn fixed_parameters_are_settable_before_initialization_inputs_while_integrating() {
        let p = settable_states(Settable::BeforeInitialized, FLOAT_WRITABLE);
        assert!(p.contains(State::InitializationMode));
        assert!(!p.contains(State::StepMode));
        assert!(settable_states(Settable::Writable, FLOAT_WRITABLE).contains(ContinuousTimeMode));
        assert_eq!(
            settable_states(Settable::Never, FLOAT_WRITABLE),
            States::NONE
        );
    }

    #[test]
    fn interface_functions_are_allowed_only_in_states_of_their_interface_or_shared_ones() {
        for &f in Function::ALL {
            for s in State::ALL {
                if let (Some(fi), Some(si)) = (f.interface(), s.interface()) {
                    if f.allowed().contains(s) {
                        assert_eq!(fi, si, "{} in {}", f.name(), s.name());
                    }
                }
            }
        }
    }
}
