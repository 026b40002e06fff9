//! The FMI 2.0 state machines of Model Exchange (§3.2.3) and Co-Simulation
//! (§4.2.4) as data: the states, and for every API function the interface it
//! belongs to and the set of states in which it may be called. The masks follow
//! the standard's tables as the Reference FMUs implement them.

/// The interface an instance was created for (`fmi2Type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl Interface {
    /// `fmi2ModelExchange` = 0, `fmi2CoSimulation` = 1.
    pub fn from_fmi2_type(code: i32) -> Option<Interface> {
        match code {
            0 => Some(Interface::ModelExchange),
            1 => Some(Interface::CoSimulation),
            _ => None,
        }
    }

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
    // (the bits are also the codes of serialized FMU states: keep them)
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepInProgress = 1 << 3,
    StepFailed = 1 << 4,
    StepCanceled = 1 << 5,
    Terminated = 1 << 6,
    Error = 1 << 7,
    Fatal = 1 << 8,
    /// Model Exchange: discrete-time equations active, time frozen.
    EventMode = 1 << 9,
    /// Model Exchange: the solver integrates, relations frozen.
    ContinuousTimeMode = 1 << 10,
}

impl State {
    /// Every state, for decoding a saved one.
    pub const ALL: [State; 11] = [
        State::Instantiated,
        State::InitializationMode,
        State::EventMode,
        State::ContinuousTimeMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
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
            State::StepComplete => "StepComplete",
            State::StepInProgress => "StepInProgress",
            State::StepFailed => "StepFailed",
            State::StepCanceled => "StepCanceled",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }

    /// The interface whose state machine has this state (`None`: both have it).
    pub fn interface(self) -> Option<Interface> {
        match self {
            State::EventMode | State::ContinuousTimeMode => Some(Interface::ModelExchange),
            State::StepComplete
            | State::StepInProgress
            | State::StepFailed
            | State::StepCanceled => Some(Interface::CoSimulation),
            _ => None,
        }
    }

    /// The state `fmi2ExitInitializationMode` leads to.
    pub fn after_initialization(interface: Interface) -> State {
        match interface {
            Interface::ModelExchange => State::EventMode,
            Interface::CoSimulation => State::StepComplete,
        }
    }
}

fmu_core::state_set!(State);

use crate::access::Settable;
use State::*;

/// Every state in which the instance is alive and not broken beyond repair.
const ALIVE: States = States::of(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
/// After initialization, where values can be read.
const READABLE: States = States::of(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
/// Where Real inputs can be set (continuous inputs also in Continuous-Time Mode).
pub const REAL_WRITABLE: States = States::of(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepComplete,
]);
/// Where Integer, Boolean and String variables can be set (discrete: not while integrating).
const DISCRETE_WRITABLE: States =
    States::of(&[Instantiated, InitializationMode, EventMode, StepComplete]);
/// Where fixed parameters can be set.
pub const BEFORE_INITIALIZED: States = States::of(&[Instantiated, InitializationMode]);
const STATUS: States = States::of(&[StepComplete, StepInProgress, StepFailed, Terminated]);
/// Where a Model Exchange solver may read the states and event indicators.
const SOLVER_READABLE: States = States::of(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);

/// The states in which `fmi2Set*` may set a variable of `settable`.
#[inline(always)]
pub const fn settable_states(settable: Settable) -> States {
    match settable {
        Settable::Never => States::NONE,
        Settable::BeforeInitialized => BEFORE_INITIALIZED,
        Settable::Writable => REAL_WRITABLE,
    }
}

fmu_core::function_list! {
    "The FMI 2.0 functions that take an instance.",
    SetDebugLogging => "fmi2SetDebugLogging",
    FreeInstance => "fmi2FreeInstance",
    SetupExperiment => "fmi2SetupExperiment",
    EnterInitializationMode => "fmi2EnterInitializationMode",
    ExitInitializationMode => "fmi2ExitInitializationMode",
    Terminate => "fmi2Terminate",
    Reset => "fmi2Reset",
    GetReal => "fmi2GetReal",
    GetInteger => "fmi2GetInteger",
    GetBoolean => "fmi2GetBoolean",
    GetString => "fmi2GetString",
    SetReal => "fmi2SetReal",
    SetInteger => "fmi2SetInteger",
    SetBoolean => "fmi2SetBoolean",
    SetString => "fmi2SetString",
    GetFmuState => "fmi2GetFMUstate",
    SetFmuState => "fmi2SetFMUstate",
    FreeFmuState => "fmi2FreeFMUstate",
    SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
    SerializeFmuState => "fmi2SerializeFMUstate",
    DeSerializeFmuState => "fmi2DeSerializeFMUstate",
    GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
    // Model Exchange
    EnterEventMode => "fmi2EnterEventMode",
    NewDiscreteStates => "fmi2NewDiscreteStates",
    EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
    CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
    SetTime => "fmi2SetTime",
    SetContinuousStates => "fmi2SetContinuousStates",
    GetDerivatives => "fmi2GetDerivatives",
    GetEventIndicators => "fmi2GetEventIndicators",
    GetContinuousStates => "fmi2GetContinuousStates",
    GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
    // Co-Simulation
    SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
    GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
    DoStep => "fmi2DoStep",
    CancelStep => "fmi2CancelStep",
    GetStatus => "fmi2GetStatus",
    GetRealStatus => "fmi2GetRealStatus",
    GetIntegerStatus => "fmi2GetIntegerStatus",
    GetBooleanStatus => "fmi2GetBooleanStatus",
    GetStringStatus => "fmi2GetStringStatus",
}

impl Function {
    /// The interface the function belongs to (`None`: both).
    pub fn interface(self) -> Option<Interface> {
        use Function::*;
        match self {
            EnterEventMode
            | NewDiscreteStates
            | EnterContinuousTimeMode
            | CompletedIntegratorStep
            | SetTime
            | SetContinuousStates
            | GetDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            SetRealInputDerivatives
            | GetRealOutputDerivatives
            | DoStep
            | CancelStep
            | GetStatus
            | GetRealStatus
            | GetIntegerStatus
            | GetBooleanStatus
            | GetStringStatus => Some(Interface::CoSimulation),
            _ => None,
        }
    }

    /// The states in which the standard allows the call. `fmi2FreeInstance` is
    /// accepted in every state, Fatal included, so that a host can always
    /// release the memory.
    // (inline: a packaged library's LTO left it a call on every fmi2DoStep)
    #[inline(always)]
    pub fn allowed(self) -> States {
        use Function::*;
        match self {
            SetDebugLogging | Reset => ALIVE,
            FreeInstance => States(ALIVE.0 | Fatal as u16),
            SetupExperiment | EnterInitializationMode => States::of(&[Instantiated]),
            ExitInitializationMode => States::of(&[InitializationMode]),
            Terminate => States::of(&[EventMode, ContinuousTimeMode, StepComplete, StepFailed]),
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => READABLE,
            SetReal => REAL_WRITABLE,
            SetInteger | SetBoolean | SetString => DISCRETE_WRITABLE,
            GetFmuState
            | SetFmuState
            | FreeFmuState
            | SerializedFmuStateSize
            | SerializeFmuState
            | DeSerializeFmuState => ALIVE,
            EnterEventMode => States::of(&[EventMode, ContinuousTimeMode]),
            NewDiscreteStates | EnterContinuousTimeMode => States::of(&[EventMode]),
            CompletedIntegratorStep | SetContinuousStates => States::of(&[ContinuousTimeMode]),
            SetTime => States::of(&[EventMode, ContinuousTimeMode]),
            GetEventIndicators | GetContinuousStates => SOLVER_READABLE,
            GetDerivatives => States::of(&[EventMode, ContinuousTimeMode, Terminated, Error]),
            GetNominalsOfContinuousStates => States::of(&[
                Instantiated,
                EventMode,
                ContinuousTimeMode,
                Terminated,
                Error,
            ]),
            SetRealInputDerivatives => {
                States::of(&[Instantiated, InitializationMode, StepComplete])
            }
            GetRealOutputDerivatives => {
                States::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error])
            }
            DoStep => States::of(&[StepComplete]),
            CancelStep => States::of(&[StepInProgress]),
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                STATUS
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_follow_the_standard() {
        assert!(Function::DoStep.allowed().contains(StepComplete));
        assert!(!Function::DoStep.allowed().contains(InitializationMode));
        assert!(!Function::GetReal.allowed().contains(Instantiated));
        assert!(Function::SetReal.allowed().contains(Instantiated));
        assert!(Function::SetReal.allowed().contains(ContinuousTimeMode));
        assert!(!Function::SetInteger.allowed().contains(ContinuousTimeMode));
        assert!(!Function::SetReal.allowed().contains(Terminated));
        assert!(!Function::Reset.allowed().contains(Fatal));
        assert!(Function::FreeInstance.allowed().contains(Fatal));
        assert!(!Function::CancelStep.allowed().contains(StepComplete));
        assert!(!Function::SetContinuousStates.allowed().contains(EventMode));
        assert!(!Function::NewDiscreteStates
            .allowed()
            .contains(ContinuousTimeMode));
    }

    #[test]
    fn fixed_parameters_are_settable_before_initialization_inputs_while_integrating() {
        let p = settable_states(Settable::BeforeInitialized);
        assert!(p.contains(State::InitializationMode));
        assert!(!p.contains(State::StepComplete));
        assert!(settable_states(Settable::Writable).contains(State::ContinuousTimeMode));
        assert_eq!(settable_states(Settable::Never), States::NONE);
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
