//! Property-based fuzzing of the FMI 2.0 C ABI: random sequences of all 44
//! functions (34 common and Co-Simulation, 10 Model Exchange), through the
//! real shared library loaded by the harness's importer, with hostile
//! arguments (NULL arrays and out-pointers, huge and zero sizes, unknown value
//! references, NaN/inf/negative step sizes and times, out-of-order
//! communication points, random Integer and Enumeration values, continuous
//! states out of range, live, stale and foreign FMU states, valid and
//! corrupted serialized states of either interface).
//!
//! The test models the FMI 2.0 state machines of Co-Simulation (§4.2.4) and
//! Model Exchange (§3.2.3) (the standard's tables of which function may be
//! called in which state, written out here independently of the layer's
//! `fmi2/src/state.rs`); each case runs on an instance of one interface, and a
//! function of the other interface is always an illegal call. It checks after
//! every call:
//! - the process survives and the status is a valid `fmi2Status` (0..=4, no
//!   fmi2Pending: the FMU is synchronous) and never fmi2Fatal (an internal panic);
//! - an illegal call returns fmi2Error and logs "illegal call sequence";
//! - a legal call returns what the standard allows for its arguments
//!   (fmi2Error for bad arguments, fmi2Discard for unavailable status kinds,
//!   failed steps, unusable states and evaluations at unusable inputs), and
//!   every fmi2Error is explained under logStatusError;
//! - outputs, derivatives, event indicators and states read back are finite,
//!   parameters finite and within their declared min/max, Integer/Enumeration
//!   values within their range, the nominal of the state its declared one;
//! - no out-of-bounds writes into the caller's arrays (sentinels after them);
//! - `fmi2GetRealStatus(fmi2LastSuccessfulTime)` matches the model's time, and
//!   `fmi2GetContinuousStates` the state last set;
//! - the inputs each configuration reads (`drive`, `mtu.geometry`,
//!   `muscle.activeForceSource`, modelled in [`Wiring`]): with `drive = auto`,
//!   fmi2ExitInitializationMode refuses the inputs of several drives given (set
//!   to a value other than their start value) and otherwise runs the one given
//!   (none: force), which `drive.used` reads back; from then on an input not
//!   read is refused by fmi2SetReal (and a nonzero derivative of it by
//!   fmi2SetRealInputDerivatives) unless at its start value.
//!
//! A second property runs a hostile prefix, `fmi2Reset`, then a valid
//! sequence (communication steps, or explicit Euler steps with event
//! iterations for Model Exchange), and compares every status and value read
//! bit for bit with the same valid sequence on a fresh instance.
//!
//! Reproducible: ChaCha with a fixed seed (override with `FUZZ_SEED=<u64>`),
//! `PROPTEST_CASES` cases (default 256), no failure persistence. Run with
//! `--nocapture` to see the number of calls made.
//!
//! Every FMU bug this fuzzer found is fixed and has its own regression test
//! at the end of the file: a deserialized state with a non-finite time or a
//! parameter outside its declared range; a non-finite output after an extreme
//! finite value went in or while tendon.leverArm was under 0.1 mm; a Model
//! Exchange instance that after `fmi2Reset` still interpolated the inputs of
//! before. Any such finding fails the fuzzer (no tolerance is left).
//! `FUZZ_COVERAGE=1` prints how often each function returned each status,
//! legal and illegal calls apart.

mod common;

use harness::importer::{raw, Fmu};
use model_description::{Causality, SimpleTypeKind, Variability, VariableKind};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock};

// ---------------------------------------------------------------- set-up

/// Every FFI call made by this file (across all cases of all tests).
static CALLS: AtomicU64 = AtomicU64::new(0);

fn count<T>(value: T) -> T {
    CALLS.fetch_add(1, Ordering::Relaxed);
    value
}

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(common::open)
}

/// The 25 FMI 2.0 functions every binary has (the FMU is FMI 2.0).
fn functions() -> &'static raw::Functions {
    fmu().functions().expect("the Achilles FMU is FMI 2.0")
}

/// The 9 Co-Simulation functions (the FMU declares `<CoSimulation>`).
fn cs_functions() -> &'static raw::CoSimulationFunctions {
    fmu()
        .co_simulation_functions()
        .expect("the Achilles FMU declares <CoSimulation>")
}

/// The 10 Model Exchange functions (the FMU declares `<ModelExchange>`).
fn me_functions() -> &'static raw::ModelExchangeFunctions {
    fmu()
        .model_exchange_functions()
        .expect("the Achilles FMU declares <ModelExchange>")
}

fn runner(salt: u8) -> TestRunner {
    let config = Config {
        cases: test_support::fuzz::cases(u32::MAX),
        max_shrink_iters: 4096,
        ..Config::default()
    };
    println!(
        "{} cases (PROPTEST_CASES; FUZZ_SEED varies the seed)",
        config.cases
    );
    test_support::fuzz::seeded(config, salt, 0x4143_4849_4c4c_4553)
}

/// How often each function returned each status, legal and illegal calls apart.
type Coverage = std::collections::BTreeMap<(String, bool, c_int), u64>;

fn coverage() -> &'static Mutex<Coverage> {
    static COVERAGE: OnceLock<Mutex<Coverage>> = OnceLock::new();
    COVERAGE.get_or_init(Default::default)
}

fn print_coverage() {
    let coverage = coverage().lock().unwrap();
    let mut line = String::new();
    for ((name, legal, status), n) in coverage.iter() {
        line.push_str(&format!(
            "  {name:32} {:7} {:8} {n}\n",
            if *legal { "legal" } else { "illegal" },
            status_names(1 << status)
        ));
    }
    println!("calls by function, legality and status:\n{line}");
}

// ---------------------------------------------------------------- the variables, from the XML

#[derive(Debug, Clone)]
struct Var {
    name: String,
    vr: u32,
    real: bool,
    causality: Causality,
    fixed: bool,
    min: Option<f64>,
    max: Option<f64>,
    start: Option<f64>,
    /// Integer: min..=max; Enumeration: the item values.
    int_range: (i32, i32),
}

struct Info {
    vars: Vec<Var>,
    reals: Vec<usize>,
    ints: Vec<usize>,
    inputs: Vec<usize>,
    params_real: Vec<usize>,
    /// The nominal of each continuous state (the variables that a `derivative` attribute names).
    nominals: Vec<f64>,
    /// numberOfEventIndicators.
    ni: usize,
}

impl Info {
    fn real(&self, vr: u32) -> Option<&Var> {
        self.vars.iter().find(|v| v.real && v.vr == vr)
    }
    fn int(&self, vr: u32) -> Option<&Var> {
        self.vars.iter().find(|v| !v.real && v.vr == vr)
    }
    fn by_name(&self, name: &str) -> &Var {
        self.vars.iter().find(|v| v.name == name).expect(name)
    }
}

fn info() -> &'static Info {
    static INFO: OnceLock<Info> = OnceLock::new();
    INFO.get_or_init(|| {
        let md = fmu().description();
        let enum_items: HashMap<String, (i32, i32)> = md
            .type_definitions
            .iter()
            .flat_map(|t| &t.simple_types)
            .filter_map(|t| match &t.kind {
                SimpleTypeKind::Enumeration(e) => {
                    let values = e.items.iter().map(|i| i.value);
                    let lo = values.clone().min()?;
                    let hi = values.max()?;
                    Some((t.name.clone(), (lo, hi)))
                }
                _ => None,
            })
            .collect();
        let all = md.variables();
        let nominals = all
            .iter()
            .filter_map(|v| match &v.kind {
                VariableKind::Real(r) => r.derivative,
                _ => None,
            })
            .map(|k| match &all[k as usize - 1].kind {
                VariableKind::Real(r) => r.nominal.unwrap_or(1.0),
                _ => panic!("a state that is not Real"),
            })
            .collect();
        let ni = md.number_of_event_indicators.unwrap_or(0) as usize;
        let mut vars = Vec::new();
        for v in md.variables() {
            let causality = v.causality.unwrap_or_default();
            let fixed = v.variability == Some(Variability::Fixed);
            let base = Var {
                name: v.name.clone(),
                vr: v.value_reference,
                real: false,
                causality,
                fixed,
                min: None,
                max: None,
                start: None,
                int_range: (i32::MIN, i32::MAX),
            };
            vars.push(match &v.kind {
                VariableKind::Real(r) => Var {
                    real: true,
                    min: r.min,
                    max: r.max,
                    start: r.start,
                    ..base
                },
                VariableKind::Integer(i) => Var {
                    int_range: (i.min.unwrap_or(i32::MIN), i.max.unwrap_or(i32::MAX)),
                    ..base
                },
                VariableKind::Enumeration(e) => Var {
                    int_range: enum_items[&e.declared_type],
                    ..base
                },
                other => panic!("the Achilles FMU has no {other:?} variables"),
            });
        }
        let pick = |f: &dyn Fn(&Var) -> bool| -> Vec<usize> {
            (0..vars.len()).filter(|&i| f(&vars[i])).collect()
        };
        Info {
            reals: pick(&|v| v.real),
            ints: pick(&|v| !v.real),
            inputs: pick(&|v| v.real && v.causality == Causality::Input),
            params_real: pick(&|v| v.real && v.causality == Causality::Parameter),
            vars,
            nominals,
            ni,
        }
    })
}

// ---------------------------------------------------------------- the logger

type Sink = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

#[derive(Debug, Clone)]
struct Message {
    instance: String,
    status: c_int,
    category: String,
    text: String,
}

/// What the importer's C logger (`raw::harness_importer_logger`) expects
/// behind `componentEnvironment`: the sink first.
#[repr(C)]
struct Env {
    sink: Sink,
    log: Mutex<Vec<Message>>,
}

unsafe extern "C" fn sink(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            "<NULL>".to_string()
        } else {
            // SAFETY: the C shim passes NUL-terminated strings or NULL.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: env is the Box<Env> of the instance being called.
    let env = unsafe { &*(env as *const Env) };
    let message = Message {
        instance: text(instance),
        status,
        category: text(category),
        text: text(message),
    };
    if let Ok(mut log) = env.log.lock() {
        log.push(message);
    }
}

impl Env {
    fn new() -> Box<Env> {
        Box::new(Env {
            sink,
            log: Mutex::new(Vec::new()),
        })
    }
    fn take(&self) -> Vec<Message> {
        std::mem::take(&mut *self.log.lock().unwrap())
    }
}

const CATEGORIES: [&str; 6] = [
    "logCalls",
    "logModel",
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
];

// ---------------------------------------------------------------- the standard's state machines

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    InitializationMode,
    /// Model Exchange: discrete-time equations active, time frozen.
    EventMode,
    /// Model Exchange: the solver integrates.
    ContinuousTimeMode,
    StepComplete,
    StepFailed,
    /// Only reachable through a crafted serialized state (steps are
    /// synchronous, fmi2CancelStep never applies).
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

impl St {
    /// The state saved as `code` in the FMU's serialized states (its bit),
    /// if an instance (`me`: of Model Exchange) can continue from it: not
    /// StepInProgress (8) nor Fatal (256), and a state of its own interface.
    fn from_code(code: u16, me: bool) -> Option<St> {
        let st = match code {
            1 => St::Instantiated,
            2 => St::InitializationMode,
            4 => St::StepComplete,
            16 => St::StepFailed,
            32 => St::StepCanceled,
            64 => St::Terminated,
            128 => St::Error,
            512 => St::EventMode,
            1024 => St::ContinuousTimeMode,
            _ => return None,
        };
        st.of_interface(me).then_some(st)
    }

    /// Whether an instance of Model Exchange (`me`) or Co-Simulation can be in this state.
    fn of_interface(self, me: bool) -> bool {
        use St::*;
        match self {
            EventMode | ContinuousTimeMode => me,
            StepComplete | StepFailed | StepCanceled => !me,
            _ => true,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum F {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    // Model Exchange
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    // Co-Simulation
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl F {
    fn c_name(self) -> String {
        format!("fmi2{self:?}").replace("FmuState", "FMUstate")
    }

    /// The interface the function belongs to: Some(true) Model Exchange,
    /// Some(false) Co-Simulation, None both.
    fn interface(self) -> Option<bool> {
        use F::*;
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
            | GetNominalsOfContinuousStates => Some(true),
            SetRealInputDerivatives
            | GetRealOutputDerivatives
            | DoStep
            | CancelStep
            | GetStatus
            | GetRealStatus
            | GetIntegerStatus
            | GetBooleanStatus
            | GetStringStatus => Some(false),
            _ => None,
        }
    }
}

/// FMI 2.0 §3.2.3 and §4.2.4, the tables of allowed calls in each state of a
/// Model Exchange (`me`) or Co-Simulation instance (StepInProgress is never
/// reached: steps are synchronous). A function of the other interface is
/// never allowed.
fn allowed(f: F, s: St, me: bool) -> bool {
    use St::*;
    use F::*;
    if f.interface().is_some_and(|i| i != me) {
        return false;
    }
    let any_but_fatal = s != Fatal;
    match f {
        SetDebugLogging | Reset => any_but_fatal,
        GetFmuState
        | SetFmuState
        | FreeFmuState
        | SerializedFmuStateSize
        | SerializeFmuState
        | DeSerializeFmuState => any_but_fatal,
        SetupExperiment | EnterInitializationMode => s == Instantiated,
        ExitInitializationMode => s == InitializationMode,
        Terminate => matches!(
            s,
            EventMode | ContinuousTimeMode | StepComplete | StepFailed
        ),
        GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => matches!(
            s,
            InitializationMode
                | EventMode
                | ContinuousTimeMode
                | StepComplete
                | StepFailed
                | StepCanceled
                | Terminated
                | Error
        ),
        SetReal => matches!(
            s,
            Instantiated | InitializationMode | EventMode | ContinuousTimeMode | StepComplete
        ),
        SetInteger | SetBoolean | SetString => {
            matches!(
                s,
                Instantiated | InitializationMode | EventMode | StepComplete
            )
        }
        // Model Exchange
        EnterEventMode | SetTime => matches!(s, EventMode | ContinuousTimeMode),
        NewDiscreteStates | EnterContinuousTimeMode => s == EventMode,
        CompletedIntegratorStep | SetContinuousStates => s == ContinuousTimeMode,
        GetDerivatives => matches!(s, EventMode | ContinuousTimeMode | Terminated | Error),
        GetEventIndicators | GetContinuousStates => matches!(
            s,
            InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error
        ),
        GetNominalsOfContinuousStates => matches!(
            s,
            Instantiated | EventMode | ContinuousTimeMode | Terminated | Error
        ),
        // Co-Simulation
        SetRealInputDerivatives => matches!(s, Instantiated | InitializationMode | StepComplete),
        GetRealOutputDerivatives => {
            matches!(
                s,
                StepComplete | StepFailed | StepCanceled | Terminated | Error
            )
        }
        DoStep => s == StepComplete,
        CancelStep => false,
        GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
            matches!(s, StepComplete | StepFailed | Terminated)
        }
    }
}

// statuses as a bit set
const OK: u8 = 1 << raw::FMI2_OK;
const WARNING: u8 = 1 << raw::FMI2_WARNING;
const DISCARD: u8 = 1 << raw::FMI2_DISCARD;
const ERROR: u8 = 1 << raw::FMI2_ERROR;

fn status_names(set: u8) -> String {
    ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]
        .iter()
        .enumerate()
        .filter(|(i, _)| set & (1 << i) != 0)
        .map(|(_, n)| *n)
        .collect::<Vec<_>>()
        .join("|")
}

// ---------------------------------------------------------------- actions

/// A value reference as the fuzzer picks it.
#[derive(Debug, Clone)]
enum VrPick {
    /// A variable of the type the function handles.
    Typed(Index),
    /// Any variable of the FMU (possibly of another type).
    AnyVar(Index),
    /// A random number (almost surely unknown).
    Raw(u32),
}

#[derive(Debug, Clone)]
enum Count {
    /// nvr = number of value references given.
    All,
    /// nvr < length of the arrays (the rest is never read).
    Fewer(Index),
    Zero,
    /// nvr in (2^20, 2^40], only ever with NULL arrays.
    Huge(u64),
}

#[derive(Debug, Clone)]
struct Arrays {
    vrs: Vec<VrPick>,
    count: Count,
    vr_null: bool,
    value_null: bool,
}

#[derive(Debug, Clone)]
enum CategoryPick {
    Known(Index),
    Unknown(String),
    Null,
}

#[derive(Debug, Clone)]
enum Categories {
    /// nCategories = 0 (categories NULL or not).
    None(bool),
    Null(u64),
    Names(Vec<CategoryPick>),
}

/// The `*FMUstate` slot of fmi2GetFMUstate / fmi2DeSerializeFMUstate / fmi2FreeFMUstate.
#[derive(Debug, Clone)]
enum Slot {
    /// The FMUstate pointer itself is NULL.
    Null,
    /// Points to a NULL fmi2FMUstate (allocate a new one).
    Fresh,
    /// Points to a live state of this instance (overwrite / free it).
    Live(Index),
    /// Points to a state freed before.
    Stale(Index),
    /// Points to a live state of another instance.
    Foreign,
}

/// An fmi2FMUstate argument.
#[derive(Debug, Clone)]
enum StateRef {
    Null,
    Live(Index),
    Stale(Index),
    Foreign,
}

#[derive(Debug, Clone)]
enum Mutation {
    FlipBit(Index, u8),
    SetByte(Index, u8),
    Truncate(Index),
    Append(Vec<u8>),
    /// Overwrites 8 bytes with a special f64 (NaN, inf, huge, ...).
    SpecialF64(Index, f64),
    SpecialI32(Index, i32),
    /// The same at the start of a field (time, lastSuccessfulTime, or a
    /// 4-byte boundary of the model data).
    FieldF64(Index, f64),
    FieldI32(Index, i32),
    /// The instance state code of the header.
    StateCode(u16),
}

#[derive(Debug, Clone)]
enum Bytes {
    /// A serialized state, as is.
    Valid(Index),
    Mutated(Index, Vec<Mutation>),
    Random(Vec<u8>),
    /// serializedState NULL with this size (up to 2^40).
    Null(u64),
    /// size 0, non-NULL pointer.
    Empty,
}

#[derive(Debug, Clone)]
enum Buffer {
    /// Exactly the size reported.
    Exact,
    /// More than needed.
    Larger(u8),
    /// Less than needed (including 0).
    Smaller(Index),
    Null(u64),
}

#[derive(Debug, Clone)]
enum TimeArg {
    /// The model's current time.
    Now,
    /// Within the FMU's tolerance of it (1e-9 relative).
    Near(f64),
    /// Off by this much.
    Off(f64),
    Value(f64),
}

/// The size argument (nx, ni) of a Model Exchange array function, and its array.
#[derive(Debug, Clone)]
struct MeArray {
    n: Nx,
    null: bool,
}

#[derive(Debug, Clone)]
enum Nx {
    /// As many as the FMU has.
    Exact,
    Zero,
    /// This many more (the array is large enough).
    More(u8),
    /// In (2^20, 2^40], only ever with a NULL array.
    Huge(u64),
}

/// The value fmi2SetContinuousStates sets.
#[derive(Debug, Clone)]
enum StatePick {
    /// An explicit Euler step of h from the state and derivative last read.
    Euler(f64),
    /// The state last read, times 1 + this.
    Scale(f64),
    Value(f64),
}

#[derive(Debug, Clone)]
enum Name {
    Valid(String),
    Null,
}

#[derive(Debug, Clone)]
struct Instantiation {
    name: Name,
    fmu_type: c_int,
    guid: u8,
    resources: u8,
    functions: u8,
    visible: bool,
    logging_on: bool,
}

#[derive(Debug, Clone)]
enum Action {
    /// The next call on the happy path from the current state.
    Advance,
    /// fmi2DoStep(now, h) in StepComplete, an integrator step of h in
    /// ContinuousTimeMode, else [`Action::Advance`].
    StepOrAdvance(f64, bool),
    SetDebugLogging(bool, Categories),
    SetupExperiment {
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    },
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal(Arrays),
    GetInteger(Arrays),
    GetBoolean(Arrays),
    GetString(Arrays),
    SetReal(Arrays, Vec<RealPick>),
    SetInteger(Arrays, Vec<i32>),
    SetBoolean(Arrays, Vec<bool>),
    SetString(Arrays),
    GetFmuState(Slot),
    SetFmuState(StateRef),
    FreeFmuState(Slot),
    SerializedSize(StateRef, bool),
    Serialize(StateRef, Buffer),
    Deserialize(Bytes, Slot),
    GetDirectionalDerivative(Arrays, Arrays),
    SetRealInputDerivatives(Arrays, Vec<i32>, Vec<f64>, bool),
    GetRealOutputDerivatives(Arrays, bool),
    DoStep(TimeArg, f64, bool),
    CancelStep,
    GetStatus(u8, c_int, bool),
    EnterEventMode,
    /// eventInfo NULL or not.
    NewDiscreteStates(bool),
    EnterContinuousTimeMode,
    /// noSetFMUStatePriorToCurrentPoint; enterEventMode NULL; terminateSimulation NULL.
    CompletedIntegratorStep(bool, bool, bool),
    /// fmi2SetTime(t + h).
    SetTime(TimeArg, f64),
    SetContinuousStates(MeArray, StatePick),
    GetDerivatives(MeArray),
    GetEventIndicators(MeArray),
    GetContinuousStates(MeArray),
    GetNominals(MeArray),
    Versions,
    /// Calls function `n` with a NULL fmi2Component.
    NullComponent(u8),
    /// fmi2Instantiate with random arguments; fmi2FreeInstance of what it returns.
    Instantiate(Instantiation),
    /// fmi2FreeInstance of the instance under test, then a new one (of the
    /// other interface if true).
    FreeAndReinstantiate(bool),
    /// Several actions in a row (a scenario from the dictionary).
    Sequence(Vec<Action>),
}

fn special_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(f64::NAN),
        Just(-f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e300),
        Just(-1e300),
        Just(f64::MAX),
        Just(f64::MIN),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(1e-300),
        Just(-1.0),
        Just(1e12),
    ]
}

/// Values to set: mostly plausible, then extreme, then anything.
fn real_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        5 => -2000.0..2000.0f64,
        3 => -0.2..0.2f64,
        2 => special_f64(),
        1 => any::<f64>(),
    ]
}

/// A value for fmi2SetReal: plausible for the variable it goes to, or any.
#[derive(Debug, Clone)]
enum RealPick {
    Plausible(f64),
    Raw(f64),
}

impl RealPick {
    /// The value for `vr` (an input of `cfg`'s instance: plausible is its
    /// start value where the instance does not read it).
    fn resolve(&self, vr: u32, cfg: &Wiring) -> f64 {
        match (self, info().real(vr)) {
            (RealPick::Plausible(u), Some(v)) if v.causality == Causality::Input => {
                match input_bit(vr) {
                    Some(bit) if !cfg.welcomes(bit) => input_start(bit),
                    _ => input_value(v, *u),
                }
            }
            (RealPick::Plausible(u), Some(v)) => match v.start {
                Some(start) if start != 0.0 => start * (1.25 + 0.75 * u),
                _ => 0.05 * u,
            },
            (RealPick::Plausible(u), None) => *u,
            (RealPick::Raw(x), _) => *x,
        }
    }
}

fn real_pick() -> impl Strategy<Value = RealPick> {
    prop_oneof![
        3 => (-1.0..1.0f64).prop_map(RealPick::Plausible),
        1 => real_value().prop_map(RealPick::Raw),
    ]
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => Just(1e-3),
        2 => Just(0.05),
        2 => 1e-6..0.2f64,
        1 => Just(1e-4),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(-1e-3),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(5e-324),
        1 => Just(1e-300),
        1 => Just(10.0),
        1 => Just(1e6),
        1 => Just(1e300),
    ]
}

fn vr_pick() -> impl Strategy<Value = VrPick> {
    prop_oneof![
        8 => any::<Index>().prop_map(VrPick::Typed),
        2 => any::<Index>().prop_map(VrPick::AnyVar),
        1 => any::<u32>().prop_map(VrPick::Raw),
        1 => prop_oneof![Just(0u32), Just(u32::MAX), Just(999), 100u32..200].prop_map(VrPick::Raw),
    ]
}

fn arrays() -> impl Strategy<Value = Arrays> {
    let clean =
        prop::collection::vec(any::<Index>().prop_map(VrPick::Typed), 1..6).prop_map(|vrs| {
            Arrays {
                vrs,
                count: Count::All,
                vr_null: false,
                value_null: false,
            }
        });
    let hostile = (
        prop::collection::vec(vr_pick(), 0..6),
        prop_oneof![
            6 => Just(Count::All),
            2 => any::<Index>().prop_map(Count::Fewer),
            2 => Just(Count::Zero),
            1 => prop_oneof![Just((1u64 << 20) + 1), (1u64 << 20) + 1..=(1u64 << 40)].prop_map(Count::Huge),
        ],
        prop::bool::weighted(0.1),
        prop::bool::weighted(0.1),
    )
        .prop_map(|(vrs, count, vr_null, value_null)| Arrays {
            vrs,
            count,
            vr_null,
            value_null,
        });
    prop_oneof![3 => clean, 1 => hostile]
}

fn slot() -> impl Strategy<Value = Slot> {
    prop_oneof![
        1 => Just(Slot::Null),
        6 => Just(Slot::Fresh),
        3 => any::<Index>().prop_map(Slot::Live),
        1 => any::<Index>().prop_map(Slot::Stale),
        1 => Just(Slot::Foreign),
    ]
}

fn state_ref() -> impl Strategy<Value = StateRef> {
    prop_oneof![
        1 => Just(StateRef::Null),
        8 => any::<Index>().prop_map(StateRef::Live),
        1 => any::<Index>().prop_map(StateRef::Stale),
        1 => Just(StateRef::Foreign),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<Index>(), 0u8..8).prop_map(|(i, b)| Mutation::FlipBit(i, b)),
        2 => (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::SetByte(i, b)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
        1 => prop::collection::vec(any::<u8>(), 1..16).prop_map(Mutation::Append),
        3 => (any::<Index>(), special_f64()).prop_map(|(i, x)| Mutation::SpecialF64(i, x)),
        2 => (any::<Index>(), prop_oneof![Just(0), Just(-1), Just(4), Just(99), Just(i32::MIN), Just(i32::MAX), any::<i32>()])
            .prop_map(|(i, x)| Mutation::SpecialI32(i, x)),
        4 => (any::<Index>(), special_f64()).prop_map(|(i, x)| Mutation::FieldF64(i, x)),
        2 => (any::<Index>(), prop_oneof![Just(0), Just(-1), Just(4), Just(99), Just(i32::MIN), any::<i32>()])
            .prop_map(|(i, x)| Mutation::FieldI32(i, x)),
        1 => prop_oneof![Just(1u16), Just(2), Just(4), Just(8), Just(16), Just(32), Just(64), Just(128), Just(256),
                Just(512), Just(1024), any::<u16>()]
            .prop_map(Mutation::StateCode),
    ]
}

fn bytes() -> impl Strategy<Value = Bytes> {
    prop_oneof![
        3 => any::<Index>().prop_map(Bytes::Valid),
        6 => (any::<Index>(), prop::collection::vec(mutation(), 1..4)).prop_map(|(i, m)| Bytes::Mutated(i, m)),
        1 => prop::collection::vec(any::<u8>(), 0..300).prop_map(Bytes::Random),
        1 => prop_oneof![Just(0u64), Just(1), Just(300), Just(1u64 << 40)].prop_map(Bytes::Null),
        1 => Just(Bytes::Empty),
    ]
}

fn int_value() -> impl Strategy<Value = i32> {
    prop_oneof![
        6 => 1..=3i32,
        3 => 1..=21i32,
        1 => Just(0),
        1 => Just(-1),
        1 => Just(22),
        1 => Just(i32::MIN),
        1 => Just(i32::MAX),
        1 => any::<i32>(),
    ]
}

fn categories() -> impl Strategy<Value = Categories> {
    let pick = prop_oneof![
        6 => any::<Index>().prop_map(CategoryPick::Known),
        1 => prop_oneof![Just("logFoo".to_string()), Just("".to_string()), Just("log%s%n%d".to_string()), Just("logcalls".to_string())]
            .prop_map(CategoryPick::Unknown),
        1 => Just(CategoryPick::Null),
    ];
    prop_oneof![
        2 => any::<bool>().prop_map(Categories::None),
        1 => prop_oneof![Just(1u64), Just(1u64 << 40)].prop_map(Categories::Null),
        6 => prop::collection::vec(pick, 1..4).prop_map(Categories::Names),
    ]
}

fn time_arg() -> impl Strategy<Value = TimeArg> {
    prop_oneof![
        12 => Just(TimeArg::Now),
        1 => prop_oneof![Just(1e-12), Just(-1e-12), Just(5e-10)].prop_map(TimeArg::Near),
        2 => prop_oneof![Just(1e-3), Just(-1e-3), Just(1.0), Just(-1e6), -10.0..10.0f64].prop_map(TimeArg::Off),
        1 => special_f64().prop_map(TimeArg::Value),
    ]
}

fn instantiation() -> impl Strategy<Value = Instantiation> {
    (
        prop_oneof![
            4 => Just(Name::Valid("other".into())),
            1 => Just(Name::Valid("".into())),
            1 => Just(Name::Valid("%s%n%d%%".into())),
            1 => Just(Name::Null),
        ],
        prop_oneof![3 => Just(raw::FMI2_CO_SIMULATION), 2 => Just(raw::FMI2_MODEL_EXCHANGE), 1 => any::<c_int>()],
        0u8..5,
        0u8..5,
        0u8..3,
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(
            |(name, fmu_type, guid, resources, functions, visible, logging_on)| Instantiation {
                name,
                fmu_type,
                guid,
                resources,
                functions,
                visible,
                logging_on,
            },
        )
}

/// Configurations worth reaching on purpose, which independent random
/// values rarely combine: parameters the FMU can only refuse as a whole at
/// fmi2ExitInitializationMode (a tendon line through the ankle, Winter's
/// foot without mass or length), and the inverse dynamics under load.
fn scenario() -> impl Strategy<Value = Vec<Action>> {
    let vr = |name: &str| VrPick::Raw(info().by_name(name).vr);
    let arrays = move |names: &[&str]| Arrays {
        vrs: names.iter().map(|n| vr(n)).collect(),
        count: Count::All,
        vr_null: false,
        value_null: false,
    };
    let set_reals = move |names: &[&str], values: Vec<f64>| {
        Action::SetReal(
            arrays(names),
            values.into_iter().map(RealPick::Raw).collect(),
        )
    };
    let set_ints =
        move |names: &[&str], values: Vec<i32>| Action::SetInteger(arrays(names), values);
    prop_oneof![
        // heel at the ankle (or on the tendon line), ground reaction in front of the ankle
        (
            prop_oneof![Just(0.0), -0.05..0.05f64],
            -0.1..0.2f64,
            0.0..900.0f64
        )
            .prop_map(move |(heel, cop, grf)| vec![
                set_ints(&["drive", "tendon.lever"], vec![3, 2]),
                set_reals(&["heel.x", "heel.y"], vec![0.0, heel]),
                set_reals(&["grf.y", "cop.x"], vec![grf, cop]),
            ]),
        // Winter's foot without body mass or segment length
        prop_oneof![
            Just(vec![0.0, 0.1, 0.0]),
            Just(vec![70.0, 0.0, 0.0]),
            Just(vec![1e-9, 0.2, 0.0])
        ]
        .prop_map(move |v| vec![
            set_ints(&["drive", "anthropometry"], vec![3, 2]),
            set_reals(&["body.mass", "foot.toe.x", "foot.toe.y"], v),
        ]),
        // the inverse dynamics under a stance load with moving inputs
        (0.0..1000.0f64, -0.1..0.25f64, -1.0..1.0f64).prop_map(move |(grf, cop, angle)| vec![
            set_ints(&["drive"], vec![3]),
            set_reals(
                &[
                    "grf.x",
                    "grf.y",
                    "cop.x",
                    "foot.angle",
                    "ankle.x",
                    "ankle.y"
                ],
                vec![0.1 * grf, grf, cop, angle, 0.0, 0.08]
            ),
        ]),
    ]
}

fn me_array() -> impl Strategy<Value = MeArray> {
    let n = prop_oneof![
        12 => Just(Nx::Exact),
        1 => Just(Nx::Zero),
        1 => (1u8..4).prop_map(Nx::More),
        1 => prop_oneof![Just((1u64 << 20) + 1), (1u64 << 20) + 1..=(1u64 << 40)].prop_map(Nx::Huge),
    ];
    (n, prop::bool::weighted(0.05)).prop_map(|(n, null)| MeArray { n, null })
}

fn state_pick() -> impl Strategy<Value = StatePick> {
    prop_oneof![
        6 => prop_oneof![Just(1e-3), Just(0.05), 1e-6..0.1f64].prop_map(StatePick::Euler),
        2 => (-0.5..0.5f64).prop_map(StatePick::Scale),
        1 => (-0.05..0.05f64).prop_map(StatePick::Value),
        2 => prop_oneof![special_f64(), Just(1e12), Just(-1e12), Just(1.0000001e12), Just(1e9)].prop_map(StatePick::Value),
    ]
}

/// The functions of Co-Simulation only.
fn cs_action() -> impl Strategy<Value = Action> {
    use Action as A;
    prop_oneof![
        4 => (
            arrays(),
            prop::collection::vec(prop_oneof![8 => Just(1), 1 => Just(0), 1 => Just(2), 1 => any::<i32>()], 6),
            prop::collection::vec(real_value(), 6),
            prop::bool::weighted(0.05),
        )
            .prop_map(|(a, o, v, n)| A::SetRealInputDerivatives(a, o, v, n)),
        1 => (arrays(), prop::bool::weighted(0.1)).prop_map(|(a, n)| A::GetRealOutputDerivatives(a, n)),
        12 => (time_arg(), step_size(), any::<bool>()).prop_map(|(t, h, n)| A::DoStep(t, h, n)),
        1 => Just(A::CancelStep),
        3 => (0u8..5, prop_oneof![6 => 0..4, 1 => Just(-1), 1 => Just(4), 1 => any::<c_int>()], prop::bool::weighted(0.1))
            .prop_map(|(w, k, n)| A::GetStatus(w, k, n)),
    ]
}

/// The functions of Model Exchange only.
fn me_action() -> impl Strategy<Value = Action> {
    use Action as A;
    prop_oneof![
        2 => Just(A::EnterEventMode),
        2 => prop::bool::weighted(0.1).prop_map(A::NewDiscreteStates),
        2 => Just(A::EnterContinuousTimeMode),
        3 => (any::<bool>(), prop::bool::weighted(0.1), prop::bool::weighted(0.1))
            .prop_map(|(n, e, t)| A::CompletedIntegratorStep(n, e, t)),
        6 => (time_arg(), step_size()).prop_map(|(t, h)| A::SetTime(t, h)),
        6 => (me_array(), state_pick()).prop_map(|(a, x)| A::SetContinuousStates(a, x)),
        4 => me_array().prop_map(A::GetDerivatives),
        3 => me_array().prop_map(A::GetEventIndicators),
        2 => me_array().prop_map(A::GetContinuousStates),
        1 => me_array().prop_map(A::GetNominals),
    ]
}

/// Any call, for an instance of Model Exchange (`me`) or Co-Simulation: the
/// functions of the other interface come rarely (they are illegal calls).
fn action(me: bool) -> impl Strategy<Value = Action> {
    use Action as A;
    let (w_cs, w_me) = if me { (3, 31) } else { (21, 2) };
    prop_oneof![
        30 => Just(A::Advance),
        2 => (any::<bool>(), categories()).prop_map(|(on, c)| A::SetDebugLogging(on, c)),
        2 => (
            prop::option::of(prop_oneof![Just(1e-6), special_f64()]),
            prop_oneof![4 => Just(0.0), 1 => -10.0..10.0f64, 1 => special_f64()],
            prop::option::of(prop_oneof![Just(1.0), Just(0.0), 0.0..5.0f64, special_f64()]),
        )
            .prop_map(|(tolerance, start, stop)| A::SetupExperiment { tolerance, start, stop }),
        1 => Just(A::EnterInitializationMode),
        1 => Just(A::ExitInitializationMode),
        2 => Just(A::Terminate),
        3 => Just(A::Reset),
        8 => arrays().prop_map(A::GetReal),
        3 => arrays().prop_map(A::GetInteger),
        1 => arrays().prop_map(A::GetBoolean),
        1 => arrays().prop_map(A::GetString),
        10 => (arrays(), prop::collection::vec(real_pick(), 6)).prop_map(|(a, v)| A::SetReal(a, v)),
        4 => (arrays(), prop::collection::vec(int_value(), 6)).prop_map(|(a, v)| A::SetInteger(a, v)),
        1 => (arrays(), prop::collection::vec(any::<bool>(), 6)).prop_map(|(a, v)| A::SetBoolean(a, v)),
        1 => arrays().prop_map(A::SetString),
        4 => slot().prop_map(A::GetFmuState),
        4 => state_ref().prop_map(A::SetFmuState),
        2 => slot().prop_map(A::FreeFmuState),
        2 => (state_ref(), prop::bool::weighted(0.1)).prop_map(|(s, n)| A::SerializedSize(s, n)),
        3 => (state_ref(), prop_oneof![
            6 => Just(Buffer::Exact),
            1 => (1u8..64).prop_map(Buffer::Larger),
            1 => any::<Index>().prop_map(Buffer::Smaller),
            1 => prop_oneof![Just(0u64), Just(200), Just(1u64 << 40)].prop_map(Buffer::Null),
        ]).prop_map(|(s, b)| A::Serialize(s, b)),
        6 => (bytes(), slot()).prop_map(|(b, s)| A::Deserialize(b, s)),
        1 => (arrays(), arrays()).prop_map(|(a, b)| A::GetDirectionalDerivative(a, b)),
        w_cs => cs_action(),
        w_me => me_action(),
        1 => Just(A::Versions),
        1 => (0u8..NULL_CALLS).prop_map(A::NullComponent),
        1 => instantiation().prop_map(A::Instantiate),
        1 => prop::bool::weighted(0.25).prop_map(A::FreeAndReinstantiate),
        2 => scenario().prop_map(A::Sequence),
    ]
}

/// Mostly well-formed calls, so that a case spends long stretches in the
/// deeper states (stepping or integrating, saving and restoring states) with
/// an occasional hostile call in between.
fn gentle_action(me: bool) -> impl Strategy<Value = Action> {
    use Action as A;
    let clean = |typed: bool| {
        prop::collection::vec(any::<Index>().prop_map(VrPick::Typed), 1..5).prop_map(move |vrs| {
            Arrays {
                vrs: if typed { vrs } else { vec![] },
                count: Count::All,
                vr_null: false,
                value_null: false,
            }
        })
    };
    let exact = MeArray {
        n: Nx::Exact,
        null: false,
    };
    let interface = if me {
        prop_oneof![
            3 => Just(A::EnterEventMode),
            2 => Just(A::GetDerivatives(exact.clone())),
            1 => Just(A::GetEventIndicators(exact.clone())),
            1 => Just(A::GetContinuousStates(exact.clone())),
        ]
        .boxed()
    } else {
        prop_oneof![
            4 => (clean(true), prop::collection::vec(-1.0..1.0f64, 6))
                .prop_map(|(a, v)| A::SetRealInputDerivatives(a, vec![1; 6], v.iter().map(|x| x * 100.0).collect(), false)),
            3 => (0u8..5, 0..4).prop_map(|(w, k)| A::GetStatus(w, k, false)),
        ]
        .boxed()
    };
    prop_oneof![
        20 => Just(A::Advance),
        20 => (prop_oneof![Just(1e-3), Just(0.05), 1e-5..0.1f64], any::<bool>())
            .prop_map(|(h, n)| A::StepOrAdvance(h, n)),
        10 => (clean(true), prop::collection::vec((-1.0..1.0f64).prop_map(RealPick::Plausible), 6))
            .prop_map(|(a, v)| A::SetReal(a, v)),
        4 => (clean(true), prop::collection::vec(1..=3i32, 6)).prop_map(|(a, v)| A::SetInteger(a, v)),
        6 => clean(true).prop_map(A::GetReal),
        2 => clean(true).prop_map(A::GetInteger),
        7 => interface,
        4 => prop_oneof![Just(Slot::Fresh), any::<Index>().prop_map(Slot::Live)].prop_map(A::GetFmuState),
        4 => any::<Index>().prop_map(|i| A::SetFmuState(StateRef::Live(i))),
        2 => any::<Index>().prop_map(|i| A::FreeFmuState(Slot::Live(i))),
        2 => any::<Index>().prop_map(|i| A::Serialize(StateRef::Live(i), Buffer::Exact)),
        3 => any::<Index>().prop_map(|i| A::Deserialize(Bytes::Valid(i), Slot::Fresh)),
        1 => Just(A::Terminate),
        1 => Just(A::Reset),
        1 => (prop_oneof![Just(0.0), 0.0..100.0f64], prop::option::of(1.0..1e3f64))
            .prop_map(|(start, stop)| A::SetupExperiment { tolerance: None, start, stop: stop.map(|s| start + s) }),
        8 => action(me),
        3 => scenario().prop_map(A::Sequence),
    ]
}

// ---------------------------------------------------------------- the instance model

/// What the test knows about the values of the Real inputs, one bit per
/// input (in the order of [`Info::inputs`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct InputBits {
    /// The value is not usable (NaN, ±inf, beyond ±1e12): the FMU refuses to
    /// step or evaluate the equations.
    bad: u32,
    /// The value is unknown.
    unsure: u32,
    /// Co-Simulation: a nonzero derivative may be set (the value moves with a step).
    ramped: u32,
    /// Model Exchange: set in Continuous-Time Mode, so that the FMU may
    /// interpolate it at the time of an evaluation (its value is then unknown).
    moving: u32,
    /// Model Exchange: set since the instance was created or reset (or its
    /// state deserialized), which the FMU remembers for its interpolation.
    recorded: u32,
    /// Which inputs the FMU reads, and which were given.
    cfg: Wiring,
}

impl InputBits {
    /// Nothing known of the values (a state deserialized from unknown bytes).
    fn unknown() -> InputBits {
        let all = (1u32 << info().inputs.len()) - 1;
        InputBits {
            unsure: all,
            ramped: all,
            cfg: Wiring {
                known: false,
                ..Wiring::default()
            },
            ..InputBits::default()
        }
    }

    /// As restored by fmi2DeSerializeFMUstate from a state saved with these
    /// bits: the values, without the tracks of a Model Exchange instance.
    fn deserialized(self) -> InputBits {
        InputBits {
            unsure: self.unsure | self.moving,
            moving: 0,
            recorded: 0,
            ..self
        }
    }

    /// Input `bit` was set to `x` (or, if `maybe`, perhaps not), on a Model
    /// Exchange instance if `me`, in Continuous-Time Mode if `ctm`.
    fn set(&mut self, bit: usize, x: f64, maybe: bool, me: bool, ctm: bool) {
        let m = 1u32 << bit;
        if me {
            self.recorded |= m;
        }
        if ctm {
            self.moving |= m;
        }
        if maybe {
            self.unsure |= m;
            // (perhaps given: what fmi2ExitInitializationMode will do is unknown)
            self.cfg.known = false;
            return;
        }
        if x != input_start(bit) {
            self.cfg.given |= m;
        }
        if usable(x) {
            self.bad &= !m;
        } else {
            self.bad |= m;
        }
        self.unsure &= !m;
        self.ramped &= !m;
        if !ctm {
            // held from now on: a jump, what came before is forgotten
            self.moving &= !m;
        }
    }

    /// The inputs the FMU may give other values at an evaluation.
    fn tracks(&self) -> u32 {
        self.moving
    }

    /// What fmi2GetDerivatives/fmi2GetEventIndicators return (with the right
    /// array) when the inputs in `tracks` may move.
    fn evaluation(&self, tracks: u32) -> u8 {
        let unknown = self.unsure | tracks;
        if self.bad & !unknown != 0 {
            DISCARD
        } else if unknown != 0 {
            OK | DISCARD | if tracks != 0 { WARNING } else { 0 }
        } else {
            OK
        }
    }
}

/// The start value of the input of bit `bit` (the value a generic master sets
/// every input to, which the FMU never refuses).
fn input_start(bit: usize) -> f64 {
    let info = info();
    info.vars[info.inputs[bit]].start.unwrap_or(0.0)
}

/// The item values of the enumerations that decide which inputs are read.
const AUTO: i32 = 5;
const GAIT2354: i32 = 2;
const EXCITATION: i32 = 2;

/// The drive (1 force, 2 length, 3 inverseDynamics, 4 joint) whose input
/// `name` is; 0: an input every drive reads (F_CE's).
fn owner(name: &str) -> i32 {
    match name {
        "tendon.forceIn" => 1,
        "mtu.lengthChange" => 2,
        "ankle.angle" | "knee.angle" => 4,
        "muscle.activeForce" | "muscle.excitation" => 0,
        // the ground reaction and the foot's motion
        _ => 3,
    }
}

/// Whether the FMU reads input `name` with drive `used`, mtu.geometry
/// `geometry` and muscle.activeForceSource `source` (the rule of the FMU's
/// documentation, written out here independently of `model/src/drive.rs`).
fn reads(name: &str, used: i32, geometry: i32, source: i32) -> bool {
    let o = owner(name);
    (o == 0 || o == used)
        && match name {
            "knee.angle" => geometry == GAIT2354,
            "muscle.excitation" => source == EXCITATION,
            "muscle.activeForce" => source != EXCITATION,
            _ => true,
        }
}

/// What the test knows of the parameters that decide which inputs the FMU
/// reads, and of the inputs given (set to a value other than their start
/// value): with `drive = auto` fmi2ExitInitializationMode takes the one drive
/// whose inputs were given (none: force) and refuses several; from then on
/// an input not read, set to a value other than its start value, is refused.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Wiring {
    /// Nothing below is known (a state deserialized from unknown bytes, or an
    /// input perhaps set).
    known: bool,
    drive: i32,
    geometry: i32,
    source: i32,
    /// One bit per input, as [`InputBits`].
    given: u32,
    /// The drive that runs, fixed at fmi2ExitInitializationMode (None before).
    fixed: Option<i32>,
}

impl Default for Wiring {
    /// A fresh instance: the start values (drive = auto, momentArm, activeForce).
    fn default() -> Wiring {
        Wiring {
            known: true,
            drive: AUTO,
            geometry: 1,
            source: 1,
            given: 0,
            fixed: None,
        }
    }
}

impl Wiring {
    /// The inputs (bits) given, and the drives that own them.
    fn given(&self) -> impl Iterator<Item = (usize, &'static str)> + '_ {
        let info = info();
        (0..info.inputs.len())
            .filter(|b| self.given & (1 << b) != 0)
            .map(move |b| (b, info.vars[info.inputs[b]].name.as_str()))
    }

    /// Whether input `bit` set to a value other than its start value is
    /// refused (None: unknown).
    fn refuses(&self, bit: usize) -> Option<bool> {
        let name = info().vars[info().inputs[bit]].name.as_str();
        match (self.known, self.fixed) {
            (false, _) => None,
            (true, None) => Some(false),
            (true, Some(used)) => Some(!reads(name, used, self.geometry, self.source)),
        }
    }

    /// What fmi2ExitInitializationMode does: Some(Ok(drive that runs)),
    /// Some(Err(why)) when it must refuse, None when unknown.
    fn exit(&self) -> Option<Result<i32, String>> {
        if !self.known {
            return None;
        }
        let used = if self.drive == AUTO {
            let mut drives: Vec<i32> = self.given().map(|(_, n)| owner(n)).collect();
            drives.retain(|&d| d != 0);
            drives.sort();
            drives.dedup();
            match drives.as_slice() {
                [] => 1,
                [one] => *one,
                several => return Some(Err(format!("inputs of drives {several:?} given"))),
            }
        } else {
            self.drive
        };
        let unread: Vec<&str> = self
            .given()
            .filter(|(_, n)| !reads(n, used, self.geometry, self.source))
            .map(|(_, n)| n)
            .collect();
        Some(if unread.is_empty() {
            Ok(used)
        } else {
            Err(format!("{unread:?} given, not read with drive {used}"))
        })
    }

    /// `drive.used`: the drive fixed, or before, `drive` (auto: force).
    fn used(&self) -> Option<i32> {
        self.known.then(|| {
            self.fixed
                .unwrap_or(if self.drive == AUTO { 1 } else { self.drive })
        })
    }

    /// Whether a plausible value for input `bit` is one other than its start
    /// value: the input is read, or (before fmi2ExitInitializationMode) may
    /// be without making it refuse (the fuzzer reaches the deeper states
    /// that way; its raw values go anywhere).
    fn welcomes(&self, bit: usize) -> bool {
        let name = info().vars[info().inputs[bit]].name.as_str();
        match (self.known, self.fixed) {
            (false, _) => false,
            (true, Some(_)) => self.refuses(bit) == Some(false),
            (true, None) => {
                let used = if self.drive != AUTO {
                    self.drive
                } else {
                    self.given()
                        .map(|(_, n)| owner(n))
                        .find(|&d| d != 0)
                        .unwrap_or(owner(name))
                };
                reads(name, used, self.geometry, self.source)
            }
        }
    }

    /// Integer `vr` set to `x` (in Instantiated or Initialization Mode).
    fn set_integer(&mut self, vr: u32, x: i32) {
        match info().int(vr).map(|v| v.name.as_str()) {
            Some("drive") => self.drive = x,
            Some("mtu.geometry") => self.geometry = x,
            Some("muscle.activeForceSource") => self.source = x,
            _ => {}
        }
    }
}

/// Whether the FMU takes `x` as a physical value: finite and within ±1e12.
fn usable(x: f64) -> bool {
    x.abs() <= 1e12
}

/// The bit of the Real input `vr` in [`InputBits`].
fn input_bit(vr: u32) -> Option<usize> {
    let info = info();
    info.inputs.iter().position(|&i| info.vars[i].vr == vr)
}

#[derive(Debug, Clone, Copy)]
struct Snap {
    st: St,
    time: f64,
    last: f64,
    extreme: bool,
    inputs: InputBits,
    x: Option<f64>,
}

/// One instance of the FMU and what the test knows about it.
struct Inst {
    c: raw::Fmi2Component,
    env: Box<Env>,
    _strings: [CString; 3],
    _callbacks: Box<raw::Fmi2CallbackFunctions>,
    name: String,
    /// Instantiated for Model Exchange (else Co-Simulation).
    me: bool,
    st: St,
    time: f64,
    last: f64,
    stop: Option<f64>,
    snaps: Vec<(usize, Snap)>,
    stale: Vec<usize>,
    /// A finite but extreme value ([`is_extreme`], or a step > 1e3 s) went in
    /// since the last reset: a non-finite output is then a known bug (see
    /// the ignored tests), not a new failure.
    extreme: bool,
    inputs: InputBits,
    /// The continuous state, when known exactly (set by fmi2SetContinuousStates).
    x: Option<f64>,
    /// The state and derivative last read, for the next Euler step.
    x_read: f64,
    dx_read: f64,
}

impl Inst {
    fn new(name: &str, me: bool) -> Inst {
        let f = functions();
        let env = Env::new();
        let callbacks = Box::new(raw::Fmi2CallbackFunctions {
            logger: Some(raw::harness_importer_logger),
            allocate_memory: Some(libc::calloc),
            free_memory: Some(libc::free),
            step_finished: None,
            component_environment: &*env as *const Env as *mut c_void,
        });
        let strings = [
            CString::new(name).unwrap(),
            CString::new(achilles::GUID).unwrap(),
            CString::new(fmu().resource_uri()).unwrap(),
        ];
        let c = count(unsafe {
            (f.fmi2Instantiate)(
                strings[0].as_ptr(),
                if me {
                    raw::FMI2_MODEL_EXCHANGE
                } else {
                    raw::FMI2_CO_SIMULATION
                },
                strings[1].as_ptr(),
                strings[2].as_ptr(),
                &*callbacks,
                raw::FMI2_FALSE,
                raw::FMI2_FALSE,
            )
        });
        assert!(!c.is_null(), "instantiate: {:?}", env.take());
        Inst {
            c,
            env,
            _strings: strings,
            _callbacks: callbacks,
            name: name.to_string(),
            me,
            st: St::Instantiated,
            time: 0.0,
            last: 0.0,
            stop: None,
            snaps: Vec::new(),
            stale: Vec::new(),
            extreme: false,
            inputs: InputBits::default(),
            x: None,
            x_read: 0.0,
            dx_read: 0.0,
        }
    }

    fn live(&self, ptr: usize) -> Option<usize> {
        self.snaps.iter().position(|(p, _)| *p == ptr)
    }

    fn snap(&self) -> Snap {
        Snap {
            st: self.st,
            time: self.time,
            last: self.last,
            extreme: self.extreme,
            inputs: self.inputs,
            x: self.x,
        }
    }

    fn restore(&mut self, snap: Snap) {
        self.st = snap.st;
        self.time = snap.time;
        self.last = snap.last;
        self.extreme = snap.extreme;
        self.inputs = snap.inputs;
        self.x = snap.x;
    }

    fn allowed(&self, f: F) -> bool {
        allowed(f, self.st, self.me)
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // fmi2FreeInstance frees the FMU states still live, in every state.
        unsafe { (functions().fmi2FreeInstance)(count(self.c)) };
    }
}

/// A serialized state, whether extreme values went into it, and what is
/// known of its inputs (None: nothing).
type Stashed = (Vec<u8>, bool, Option<InputBits>);

/// Everything one case works with.
struct World {
    main: Inst,
    other: Inst,
    foreign: usize,
    /// Serialized states.
    stash: Vec<Stashed>,
}

/// The serialized state of a fresh instance (Model Exchange if `me`), after
/// initialization if `initialized` (in EventMode or StepComplete).
fn serialized_fresh(me: bool, initialized: bool) -> Vec<u8> {
    let f = functions();
    let i = Inst::new("stash", me);
    let mut state: raw::Fmi2FmuState = ptr::null_mut();
    let mut size = 0usize;
    let mut statuses = vec![];
    unsafe {
        if initialized {
            statuses.push(count((f.fmi2SetupExperiment)(i.c, 0, 0.0, 0.0, 0, 0.0)));
            statuses.push(count((f.fmi2EnterInitializationMode)(i.c)));
            statuses.push(count((f.fmi2ExitInitializationMode)(i.c)));
        }
        statuses.push(count((f.fmi2GetFMUstate)(i.c, &mut state)));
        statuses.push(count((f.fmi2SerializedFMUstateSize)(i.c, state, &mut size)));
    }
    let mut bytes = vec![0u8; size];
    statuses.push(count(unsafe {
        (f.fmi2SerializeFMUstate)(i.c, state, bytes.as_mut_ptr().cast(), size)
    }));
    assert!(
        statuses.iter().all(|&s| s == raw::FMI2_OK),
        "{statuses:?}: {:?}",
        i.env.take()
    );
    bytes
}

impl World {
    /// The instance under test is of Model Exchange if `me`.
    fn new(me: bool) -> World {
        let mut other = Inst::new("other", false);
        let f = functions();
        let mut state: raw::Fmi2FmuState = ptr::null_mut();
        let status = count(unsafe { (f.fmi2GetFMUstate)(other.c, &mut state) });
        assert_eq!(status, raw::FMI2_OK);
        let foreign = state as usize;
        other.snaps.push((foreign, other.snap()));
        // valid serialized states to start the stash with: of a fresh
        // instance, and initialized ones of either interface
        let fresh = Some(InputBits::default());
        // (initialized with nothing given: drive = auto ran the force drive)
        let at_rest = Some(InputBits {
            cfg: Wiring {
                fixed: Some(1),
                ..Wiring::default()
            },
            ..InputBits::default()
        });
        World {
            main: Inst::new("fuzz", me),
            other,
            foreign,
            stash: vec![
                (serialized_fresh(false, false), false, fresh),
                (serialized_fresh(true, true), false, at_rest),
                (serialized_fresh(false, true), false, at_rest),
            ],
        }
    }
}

// ---------------------------------------------------------------- running one action

type Outcome = Result<(), String>;

/// Checks `status` against the allowed set, logs and the state machine, and
/// applies its consequence to the model. `on_ok` runs for fmi2OK/fmi2Warning.
fn settle(
    inst: &mut Inst,
    function: F,
    legal: bool,
    status: c_int,
    expect: u8,
    what: &str,
) -> Outcome {
    let messages = inst.env.take();
    let name = function.c_name();
    *coverage()
        .lock()
        .unwrap()
        .entry((name.clone(), legal, status))
        .or_default() += 1;
    let context = || {
        format!(
            "{name} in state {:?} ({what}) returned {status}; log: {messages:?}",
            inst.st
        )
    };
    if !(0..=4).contains(&status) {
        return Err(format!("out-of-range status: {}", context()));
    }
    if status == raw::FMI2_FATAL {
        return Err(format!("fmi2Fatal (an internal panic): {}", context()));
    }
    let expect = if legal { expect } else { ERROR };
    if expect & (1 << status) == 0 {
        return Err(format!(
            "expected {} ({}): {}",
            status_names(expect),
            if legal { "legal call" } else { "illegal call" },
            context()
        ));
    }
    for m in &messages {
        if m.instance != inst.name || !CATEGORIES.contains(&m.category.as_str()) {
            return Err(format!("bad log message {m:?}: {}", context()));
        }
        if !(0..=4).contains(&m.status) {
            return Err(format!("bad log status {m:?}: {}", context()));
        }
    }
    if status == raw::FMI2_ERROR {
        let explained = messages.iter().any(|m| {
            m.category == "logStatusError" && m.status == raw::FMI2_ERROR && m.text.contains(&name)
        });
        if !explained {
            return Err(format!("fmi2Error without a logged reason: {}", context()));
        }
        if !legal
            && !messages
                .iter()
                .any(|m| m.text.contains("illegal call sequence"))
        {
            return Err(format!("illegal call not logged as such: {}", context()));
        }
        inst.st = St::Error;
    }
    Ok(())
}

/// Resolved array arguments: pointers and count, with the buffers kept alive.
struct Resolved<T> {
    vrs: Vec<u32>,
    values: Vec<T>,
    nvr: usize,
    vr_null: bool,
    value_null: bool,
}

impl<T: Copy> Resolved<T> {
    fn vr_ptr(&self) -> *const u32 {
        if self.vr_null {
            ptr::null()
        } else {
            self.vrs.as_ptr()
        }
    }
    fn value_ptr(&mut self) -> *mut T {
        if self.value_null {
            ptr::null_mut()
        } else {
            self.values.as_mut_ptr()
        }
    }
    /// The value references the FMU reads, or None when it must refuse
    /// before reading them (NULL arrays or a huge count).
    fn read(&self) -> Option<&[u32]> {
        (!(self.vr_null || self.value_null) && self.nvr <= self.vrs.len())
            .then(|| &self.vrs[..self.nvr])
    }
}

fn resolve<T: Copy>(
    a: &Arrays,
    typed: &[usize],
    fill: impl Fn(usize, u32) -> T,
    pad: T,
) -> Resolved<T> {
    let all = info();
    let vrs: Vec<u32> = a
        .vrs
        .iter()
        .map(|p| match p {
            VrPick::Typed(i) if !typed.is_empty() => all.vars[typed[i.index(typed.len())]].vr,
            VrPick::Typed(i) | VrPick::AnyVar(i) => all.vars[i.index(all.vars.len())].vr,
            VrPick::Raw(r) => *r,
        })
        .collect();
    let (nvr, nulls) = match &a.count {
        Count::All => (vrs.len(), false),
        Count::Fewer(i) => (i.index(vrs.len().max(1)).min(vrs.len()), false),
        Count::Zero => (0, false),
        Count::Huge(n) => (*n as usize, true),
    };
    // one sentinel past the end to catch writes beyond nvr
    let mut values: Vec<T> = vrs.iter().enumerate().map(|(i, &vr)| fill(i, vr)).collect();
    values.push(pad);
    Resolved {
        vr_null: nulls || a.vr_null,
        value_null: nulls || a.value_null,
        vrs,
        values,
        nvr,
    }
}

const SENTINEL: f64 = -1.234_567_890_123e-77;

/// A finite value of a magnitude no physical quantity of the model has:
/// beyond 1e12 or, not zero, below 1e-100.
fn is_extreme(x: f64) -> bool {
    x.is_finite() && (x.abs() > 1e12 || (x != 0.0 && x.abs() < 1e-100))
}

/// Whether the FMU reads an extreme value from `r`.
fn extreme(r: &Resolved<f64>) -> bool {
    r.read().is_some() && r.values[..r.nvr].iter().any(|&x| is_extreme(x))
}

/// How many leading elements of `r.values` the FMU may write.
fn written<T: Copy>(r: &Resolved<T>) -> usize {
    if r.read().is_some() {
        r.nvr
    } else {
        0
    }
}

/// What fmi2GetReal/fmi2GetInteger must return for arrays `r`.
fn get_expect<T: Copy>(r: &Resolved<T>, known: impl Fn(u32) -> bool) -> u8 {
    if r.nvr == 0 {
        return OK;
    }
    match r.read() {
        Some(vrs) if vrs.iter().all(|&v| known(v)) => OK,
        _ => ERROR,
    }
}

/// The value references of a call whose every entry is an error (no such type).
fn none_expect<T: Copy>(r: &Resolved<T>) -> u8 {
    if r.nvr == 0 {
        OK
    } else {
        ERROR
    }
}

fn check_reals(vrs: &[u32], values: &[f64], w: &mut World) -> Outcome {
    let info = info();
    for (&vr, &x) in vrs.iter().zip(values) {
        let v = info.real(vr).expect("checked");
        match v.causality {
            Causality::Output => check_output(&format!("output {}", v.name), x, w)?,
            Causality::Parameter => {
                let in_range =
                    x.is_finite() && v.min.is_none_or(|m| x >= m) && v.max.is_none_or(|m| x <= m);
                if !in_range {
                    return Err(format!(
                        "parameter {} = {x} read back, outside its declared range {:?}..{:?}",
                        v.name, v.min, v.max
                    ));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Checks that a computed value (an output, derivative, event indicator or
/// state) is finite; the error says whether extreme values went in or the
/// lever arm was degenerate (the conditions of the bugs once found).
fn check_output(what: &str, x: f64, w: &World) -> Outcome {
    if x.is_finite() {
        return Ok(());
    }
    let context = if w.main.extreme {
        " after extreme finite values went in"
    } else if degenerate_lever(w) {
        " with tendon.leverArm < 0.1 mm"
    } else {
        ""
    };
    Err(format!(
        "{what} = {x} is not finite{context} (state {:?})",
        w.main.st
    ))
}

/// Whether the instance reports a tendon lever arm under 0.1 mm (heel on
/// the tendon line): the condition of `a_degenerate_lever_is_refused_or_harmless`.
fn degenerate_lever(w: &World) -> bool {
    let vr = info().by_name("tendon.leverArm").vr;
    let mut r = f64::NAN;
    let s = count(unsafe { (functions().fmi2GetReal)(w.main.c, &vr, 1, &mut r) });
    s == raw::FMI2_OK && r.abs() < 1e-4
}

fn check_sentinels<T: PartialEq + Copy + std::fmt::Debug>(
    values: &[T],
    from: usize,
    original: impl Fn(usize) -> T,
    what: &str,
) -> Outcome {
    for (i, v) in values.iter().enumerate().skip(from) {
        if *v != original(i) {
            return Err(format!(
                "{what}: element {i} beyond nvr = {from} was written: {v:?}"
            ));
        }
    }
    Ok(())
}

/// Classification of one element of fmi2SetReal/fmi2SetInteger.
enum Elem {
    Bad,
    MaybeBad,
    Warn,
    MaybeWarn,
    Good,
}

fn combine(elems: impl Iterator<Item = Elem>) -> u8 {
    let (mut may_error, mut must_warn, mut may_warn) = (false, false, false);
    for e in elems {
        match e {
            Elem::Bad => return ERROR,
            Elem::MaybeBad => may_error = true,
            Elem::Warn => must_warn = true,
            Elem::MaybeWarn => may_warn = true,
            Elem::Good => {}
        }
    }
    let ok = if must_warn {
        WARNING
    } else if may_warn {
        OK | WARNING
    } else {
        OK
    };
    ok | if may_error { ERROR } else { 0 }
}

fn classify_real(vr: u32, x: f64, st: St, cfg: &Wiring) -> Elem {
    let Some(v) = info().real(vr) else {
        return Elem::Bad;
    };
    if v.causality == Causality::Output {
        return Elem::Bad;
    }
    if v.fixed && !matches!(st, St::Instantiated | St::InitializationMode) {
        return Elem::Bad;
    }
    if v.causality == Causality::Parameter && !x.is_finite() {
        return Elem::Bad;
    }
    if v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m) {
        return Elem::Bad;
    }
    if v.causality == Causality::Parameter {
        return Elem::MaybeBad;
    }
    // an input the configuration does not read: refused unless at its start value
    if let Some(bit) = input_bit(vr).filter(|&b| x != input_start(b)) {
        match cfg.refuses(bit) {
            Some(true) => return Elem::Bad,
            None => return Elem::MaybeBad,
            Some(false) => {}
        }
    }
    // the FMU refuses to step on inputs beyond ±1e12 (no physical value is
    // near it), and says so at the setter, as for non-finite ones
    if !x.is_finite() || x.abs() > 1e12 {
        Elem::Warn
    } else if v.name == "tendon.forceIn" && x < 0.0 {
        Elem::MaybeWarn
    } else if v.name == "muscle.excitation" && !(0.0..=1.0).contains(&x) {
        // clamped to [0, 1], with a warning once per instance
        Elem::MaybeWarn
    } else if match v.name.as_str() {
        // outside the range of the gait2354 length fit: a warning once per instance when
        // mtu.geometry = gait2354 (model/src/joint/med_gas_r.rs)
        "ankle.angle" => !(-0.6..=0.45).contains(&x),
        "knee.angle" => !(-1.6..=0.17).contains(&x),
        _ => false,
    } {
        Elem::MaybeWarn
    } else {
        Elem::Good
    }
}

fn classify_int(vr: u32, x: i32, st: St) -> Elem {
    let Some(v) = info().int(vr) else {
        return Elem::Bad;
    };
    if matches!(
        v.causality,
        Causality::Output | Causality::CalculatedParameter
    ) {
        return Elem::Bad;
    }
    if v.fixed && !matches!(st, St::Instantiated | St::InitializationMode) {
        return Elem::Bad;
    }
    if x < v.int_range.0 || x > v.int_range.1 {
        return Elem::Bad;
    }
    Elem::Good
}

/// The FMU state pointer for `r` (and whether it is a live one of `inst`).
fn state_ptr(r: &StateRef, inst: &Inst, foreign: usize) -> usize {
    match r {
        StateRef::Null => 0,
        StateRef::Live(i) if !inst.snaps.is_empty() => inst.snaps[i.index(inst.snaps.len())].0,
        StateRef::Live(_) => 0,
        StateRef::Stale(i) if !inst.stale.is_empty() => inst.stale[i.index(inst.stale.len())],
        StateRef::Stale(_) => 0,
        StateRef::Foreign => foreign,
    }
}

fn slot_content(s: &Slot, inst: &Inst, foreign: usize) -> Option<usize> {
    match s {
        Slot::Null => None,
        Slot::Fresh => Some(0),
        Slot::Live(i) => Some(state_ptr(&StateRef::Live(*i), inst, foreign)),
        Slot::Stale(i) => Some(state_ptr(&StateRef::Stale(*i), inst, foreign)),
        Slot::Foreign => Some(foreign),
    }
}

/// Header of a serialized state: (state code, time, last successful time).
fn decode_header(b: &[u8]) -> Option<(u16, f64, f64)> {
    let rest = b.strip_prefix(b"FMI2FMUs".as_slice())?;
    let (len, rest) = rest.split_first_chunk::<4>()?;
    let len = u32::from_le_bytes(*len) as usize;
    let (guid, rest) = rest.split_at_checked(len)?;
    if guid != achilles::GUID.as_bytes() {
        return None;
    }
    let (time, rest) = rest.split_first_chunk::<8>()?;
    let (last, rest) = rest.split_first_chunk::<8>()?;
    let (code, _) = rest.split_first_chunk::<2>()?;
    Some((
        u16::from_le_bytes(*code),
        f64::from_le_bytes(*time),
        f64::from_le_bytes(*last),
    ))
}

/// Offsets in a serialized state: marker (8), GUID length (4), GUID, time,
/// lastSuccessfulTime, state code (2), then the model data.
const HEADER_TIME: usize = 8 + 4 + 38;
const MODEL_DATA: usize = HEADER_TIME + 8 + 8 + 2;

fn mutate(mut b: Vec<u8>, mutations: &[Mutation]) -> Vec<u8> {
    for m in mutations {
        let n = b.len();
        match m {
            Mutation::FlipBit(i, bit) if n > 0 => b[i.index(n)] ^= 1 << bit,
            Mutation::SetByte(i, x) if n > 0 => b[i.index(n)] = *x,
            Mutation::Truncate(i) => b.truncate(i.index(n.max(1))),
            Mutation::Append(extra) => b.extend_from_slice(extra),
            Mutation::SpecialF64(i, x) if n >= 8 => {
                let at = i.index(n - 7);
                b[at..at + 8].copy_from_slice(&x.to_le_bytes());
            }
            Mutation::SpecialI32(i, x) if n >= 4 => {
                let at = i.index(n - 3);
                b[at..at + 4].copy_from_slice(&x.to_le_bytes());
            }
            Mutation::FieldF64(i, x) if n >= MODEL_DATA + 8 => {
                let fields = 2 + (n - MODEL_DATA - 8) / 4 + 1;
                let at = match i.index(fields) {
                    0 => HEADER_TIME,
                    1 => HEADER_TIME + 8,
                    k => MODEL_DATA + 4 * (k - 2),
                };
                b[at..at + 8].copy_from_slice(&x.to_le_bytes());
            }
            Mutation::FieldI32(i, x) if n >= MODEL_DATA + 4 => {
                let at = MODEL_DATA + 4 * i.index((n - MODEL_DATA - 4) / 4 + 1);
                b[at..at + 4].copy_from_slice(&x.to_le_bytes());
            }
            Mutation::StateCode(code) if n >= MODEL_DATA => {
                b[MODEL_DATA - 2..MODEL_DATA].copy_from_slice(&code.to_le_bytes());
            }
            _ => {}
        }
    }
    b
}

/// Reads every Real and Integer variable (in states that allow it) and checks them.
fn read_all(w: &mut World) -> Outcome {
    let info = info();
    let f = functions();
    let vrs: Vec<u32> = info.reals.iter().map(|&i| info.vars[i].vr).collect();
    let mut values = vec![0.0; vrs.len()];
    let status =
        count(unsafe { (f.fmi2GetReal)(w.main.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) });
    let legal = w.main.allowed(F::GetReal);
    let expect = OK
        | if w.main.inputs.tracks() != 0 {
            WARNING
        } else {
            0
        };
    settle(&mut w.main, F::GetReal, legal, status, expect, "all Reals")?;
    if legal {
        check_reals(&vrs, &values, w)?;
    }
    Ok(())
}

/// Sets tendon.forceIn to a plausible value that moves with time, where the
/// instance reads it (the force drive).
fn set_force(w: &mut World) -> Outcome {
    let force = info().by_name("tendon.forceIn").vr;
    if w.main
        .inputs
        .cfg
        .refuses(input_bit(force).expect("an input"))
        != Some(false)
    {
        return Ok(());
    }
    let phase = (w.main.time * 7.0).sin().abs();
    let value = 100.0 + 1000.0 * if phase.is_finite() { phase } else { 0.5 };
    let action = Action::SetReal(
        Arrays {
            vrs: vec![VrPick::Raw(force)],
            count: Count::All,
            vr_null: false,
            value_null: false,
        },
        vec![RealPick::Raw(value)],
    );
    apply(&action, w)
}

/// One explicit Euler step of `h` as a Model Exchange master takes it.
fn integrator_step(h: f64, no_prior: bool) -> Vec<Action> {
    let exact = || MeArray {
        n: Nx::Exact,
        null: false,
    };
    vec![
        Action::GetContinuousStates(exact()),
        Action::GetDerivatives(exact()),
        Action::SetTime(TimeArg::Now, h),
        Action::SetContinuousStates(exact(), StatePick::Euler(h)),
        Action::CompletedIntegratorStep(no_prior, false, false),
        Action::GetEventIndicators(exact()),
    ]
}

impl TimeArg {
    /// The time this stands for when the model's time is `now`.
    fn resolve(&self, now: f64) -> f64 {
        match self {
            TimeArg::Now => now,
            TimeArg::Near(d) => now + d * now.abs().max(1.0),
            TimeArg::Off(d) => now + d,
            TimeArg::Value(x) => *x,
        }
    }
}

/// The array argument of a Model Exchange function for an FMU with
/// `expected` elements: the size passed, and a buffer with sentinels after it.
struct MeArg {
    n: usize,
    null: bool,
    /// n is the FMU's number and the array there.
    valid: bool,
    expected: usize,
    values: Vec<f64>,
}

impl MeArg {
    fn new(a: &MeArray, expected: usize, fill: f64) -> MeArg {
        let (n, null) = match a.n {
            Nx::Exact => (expected, a.null),
            Nx::Zero => (0, a.null),
            Nx::More(k) => (expected + usize::from(k), a.null),
            Nx::Huge(n) => (n as usize, true),
        };
        MeArg {
            n,
            null,
            valid: n == expected && (n == 0 || !null),
            expected,
            values: vec![fill; expected + 4],
        }
    }

    fn ptr(&self) -> *const f64 {
        if self.null {
            ptr::null()
        } else {
            self.values.as_ptr()
        }
    }

    fn ptr_mut(&mut self) -> *mut f64 {
        if self.null {
            ptr::null_mut()
        } else {
            self.values.as_mut_ptr()
        }
    }

    /// Every element written on success (`ok`), none past them, none at all otherwise.
    fn check(&self, ok: bool, function: &str) -> Outcome {
        let written = if ok { self.expected } else { 0 };
        if let Some(i) = self.values[..written]
            .iter()
            .position(|x| x.to_bits() == SENTINEL.to_bits())
        {
            return Err(format!(
                "{function} returned OK without writing element {i}"
            ));
        }
        check_sentinels(&self.values, written, |_| SENTINEL, function)
    }
}

fn apply(action: &Action, w: &mut World) -> Outcome {
    let f = *functions();
    let info = info();
    let st = w.main.st;
    let c = w.main.c;
    match action {
        Action::Advance => {
            return match st {
                St::Instantiated => {
                    apply(
                        &Action::SetupExperiment {
                            tolerance: None,
                            start: 0.0,
                            stop: None,
                        },
                        w,
                    )?;
                    apply(&Action::EnterInitializationMode, w)
                }
                St::InitializationMode => apply(&Action::ExitInitializationMode, w),
                St::StepComplete => {
                    set_force(w)?;
                    apply(&Action::DoStep(TimeArg::Now, 1e-3, false), w)?;
                    read_all(w)
                }
                St::EventMode => {
                    set_force(w)?;
                    apply(&Action::NewDiscreteStates(false), w)?;
                    apply(&Action::EnterContinuousTimeMode, w)
                }
                St::ContinuousTimeMode => {
                    set_force(w)?;
                    apply(&Action::Sequence(integrator_step(1e-3, false)), w)?;
                    read_all(w)
                }
                St::StepFailed | St::StepCanceled | St::Terminated | St::Error => {
                    apply(&Action::Reset, w)
                }
                St::Fatal => Ok(()),
            };
        }
        Action::StepOrAdvance(h, no_prior) => {
            return match st {
                St::StepComplete => apply(&Action::DoStep(TimeArg::Now, *h, *no_prior), w),
                St::ContinuousTimeMode => {
                    apply(&Action::Sequence(integrator_step(*h, *no_prior)), w)
                }
                _ => apply(&Action::Advance, w),
            };
        }
        Action::SetDebugLogging(on, cats) => {
            let legal = w.main.allowed(F::SetDebugLogging);
            let known: Vec<CString> = CATEGORIES
                .iter()
                .map(|c| CString::new(*c).unwrap())
                .collect();
            let mut owned = Vec::new();
            let (n, pointers, expect): (usize, Vec<*const c_char>, u8) = match cats {
                Categories::None(null) => (
                    0,
                    if *null {
                        vec![]
                    } else {
                        vec![known[0].as_ptr()]
                    },
                    OK,
                ),
                Categories::Null(n) => (*n as usize, vec![], ERROR),
                Categories::Names(names) => {
                    let mut bad = false;
                    let pointers = names
                        .iter()
                        .map(|p| match p {
                            CategoryPick::Known(i) => known[i.index(known.len())].as_ptr(),
                            CategoryPick::Unknown(s) => {
                                bad = true;
                                owned.push(CString::new(s.as_str()).unwrap());
                                owned.last().unwrap().as_ptr()
                            }
                            CategoryPick::Null => {
                                bad = true;
                                ptr::null()
                            }
                        })
                        .collect::<Vec<_>>();
                    (pointers.len(), pointers, if bad { ERROR } else { OK })
                }
            };
            let p = if pointers.is_empty() {
                ptr::null()
            } else {
                pointers.as_ptr()
            };
            let s = count(unsafe { (f.fmi2SetDebugLogging)(c, c_int::from(*on), n, p) });
            settle(
                &mut w.main,
                F::SetDebugLogging,
                legal,
                s,
                expect,
                &format!("{cats:?}"),
            )?;
        }
        Action::SetupExperiment {
            tolerance,
            start,
            stop,
        } => {
            let legal = w.main.allowed(F::SetupExperiment);
            let bad = !start.is_finite() || stop.is_some_and(|s| !(s.is_finite() && s >= *start));
            let s = count(unsafe {
                (f.fmi2SetupExperiment)(
                    c,
                    c_int::from(tolerance.is_some()),
                    tolerance.unwrap_or(0.0),
                    *start,
                    c_int::from(stop.is_some()),
                    stop.unwrap_or(0.0),
                )
            });
            settle(
                &mut w.main,
                F::SetupExperiment,
                legal,
                s,
                if bad { ERROR } else { OK },
                "",
            )?;
            if legal && s == raw::FMI2_OK {
                w.main.time = *start;
                w.main.last = *start;
                w.main.stop = *stop;
            }
        }
        Action::EnterInitializationMode => {
            let legal = w.main.allowed(F::EnterInitializationMode);
            let s = count(unsafe { (f.fmi2EnterInitializationMode)(c) });
            settle(&mut w.main, F::EnterInitializationMode, legal, s, OK, "")?;
            if legal && s == raw::FMI2_OK {
                w.main.st = St::InitializationMode;
            }
        }
        Action::ExitInitializationMode => {
            let legal = w.main.allowed(F::ExitInitializationMode);
            let s = count(unsafe { (f.fmi2ExitInitializationMode)(c) });
            // parameters that only the inverse dynamics can check are refused
            // here, and the inputs given that the drive (auto's choice) does not read
            let exit = w.main.inputs.cfg.exit();
            let expect = match &exit {
                Some(Err(_)) => ERROR,
                _ => OK | WARNING | ERROR,
            };
            let why = format!("{exit:?} of {:?}", w.main.inputs.cfg);
            settle(
                &mut w.main,
                F::ExitInitializationMode,
                legal,
                s,
                expect,
                &why,
            )?;
            if legal && s <= raw::FMI2_WARNING {
                w.main.st = if w.main.me {
                    St::EventMode
                } else {
                    St::StepComplete
                };
                match exit {
                    Some(Ok(used)) => w.main.inputs.cfg.fixed = Some(used),
                    _ => w.main.inputs.cfg.known = false,
                }
            }
        }
        Action::Terminate => {
            let legal = w.main.allowed(F::Terminate);
            let s = count(unsafe { (f.fmi2Terminate)(c) });
            settle(&mut w.main, F::Terminate, legal, s, OK, "")?;
            if legal && s == raw::FMI2_OK {
                w.main.st = St::Terminated;
            }
        }
        Action::Reset => {
            let legal = w.main.allowed(F::Reset);
            let s = count(unsafe { (f.fmi2Reset)(c) });
            settle(&mut w.main, F::Reset, legal, s, OK, "")?;
            if legal && s == raw::FMI2_OK {
                w.main.st = St::Instantiated;
                w.main.time = 0.0;
                w.main.last = 0.0;
                w.main.stop = None;
                w.main.extreme = false;
                // (the FMU forgets the inputs of before, as a fresh instance)
                w.main.inputs = InputBits::default();
                w.main.x = None;
            }
        }
        Action::GetReal(a) => {
            let legal = w.main.allowed(F::GetReal);
            let mut r = resolve(a, &info.reals, |_, _| SENTINEL, SENTINEL);
            let expect = get_expect(&r, |v| info.real(v).is_some());
            // (Model Exchange: moving inputs are brought to the present time first)
            let moving = w.main.inputs.tracks() != 0;
            let expect = expect
                | if moving && expect & OK != 0 {
                    WARNING
                } else {
                    0
                };
            let s = count(unsafe { (f.fmi2GetReal)(c, r.vr_ptr(), r.nvr, r.value_ptr()) });
            settle(
                &mut w.main,
                F::GetReal,
                legal,
                s,
                expect,
                &format!("vr {:?} nvr {}", r.vrs, r.nvr),
            )?;
            check_sentinels(&r.values, written(&r), |_| SENTINEL, "fmi2GetReal")?;
            if legal && s <= raw::FMI2_WARNING && r.nvr > 0 {
                if let Some(i) = r.values[..r.nvr]
                    .iter()
                    .position(|x| x.to_bits() == SENTINEL.to_bits())
                {
                    return Err(format!(
                        "fmi2GetReal returned OK without writing value[{i}]"
                    ));
                }
                let vrs = r.vrs[..r.nvr].to_vec();
                check_reals(&vrs, &r.values[..r.nvr], w)?;
            }
        }
        Action::GetInteger(a) => {
            let legal = w.main.allowed(F::GetInteger);
            let mut r = resolve(a, &info.ints, |_, _| i32::MIN + 7, i32::MIN + 7);
            let expect = get_expect(&r, |v| info.int(v).is_some());
            let s = count(unsafe { (f.fmi2GetInteger)(c, r.vr_ptr(), r.nvr, r.value_ptr()) });
            settle(
                &mut w.main,
                F::GetInteger,
                legal,
                s,
                expect,
                &format!("vr {:?} nvr {}", r.vrs, r.nvr),
            )?;
            check_sentinels(&r.values, written(&r), |_| i32::MIN + 7, "fmi2GetInteger")?;
            if legal && s == raw::FMI2_OK {
                for (&vr, &x) in r.vrs.iter().zip(&r.values).take(r.nvr) {
                    let v = info.int(vr).unwrap();
                    if x < v.int_range.0 || x > v.int_range.1 {
                        return Err(format!(
                            "{} = {x} read back, outside {:?}",
                            v.name, v.int_range
                        ));
                    }
                    let cfg = w.main.inputs.cfg;
                    if let Some(used) = cfg.used().filter(|_| v.name == "drive.used") {
                        if x != used {
                            return Err(format!(
                                "drive.used = {x} read back, {used} expected of {cfg:?}"
                            ));
                        }
                    }
                }
            }
        }
        Action::GetBoolean(a) => {
            let legal = w.main.allowed(F::GetBoolean);
            let mut r = resolve(a, &[], |_, _| 7, 7);
            let s = count(unsafe { (f.fmi2GetBoolean)(c, r.vr_ptr(), r.nvr, r.value_ptr()) });
            settle(&mut w.main, F::GetBoolean, legal, s, none_expect(&r), "")?;
            check_sentinels(&r.values, 0, |_| 7, "fmi2GetBoolean")?;
        }
        Action::GetString(a) => {
            let legal = w.main.allowed(F::GetString);
            let mut r = resolve(
                a,
                &[],
                |_, _| 7usize as *const c_char,
                7usize as *const c_char,
            );
            let s = count(unsafe { (f.fmi2GetString)(c, r.vr_ptr(), r.nvr, r.value_ptr()) });
            settle(&mut w.main, F::GetString, legal, s, none_expect(&r), "")?;
            check_sentinels(&r.values, 0, |_| 7usize as *const c_char, "fmi2GetString")?;
        }
        Action::SetReal(a, values) => {
            let legal = w.main.allowed(F::SetReal);
            let cfg = w.main.inputs.cfg;
            let mut r = resolve(
                a,
                &info
                    .inputs
                    .iter()
                    .chain(&info.params_real)
                    .copied()
                    .collect::<Vec<_>>(),
                |i, vr| values[i % values.len()].resolve(vr, &cfg),
                0.0,
            );
            let expect = match r.read() {
                _ if r.nvr == 0 => OK,
                Some(vrs) => combine(
                    vrs.iter()
                        .zip(&r.values)
                        .map(|(&v, &x)| classify_real(v, x, st, &cfg)),
                ),
                None => ERROR,
            };
            w.main.extreme |= extreme(&r);
            let s = count(unsafe { (f.fmi2SetReal)(c, r.vr_ptr(), r.nvr, r.value_ptr()) });
            settle(
                &mut w.main,
                F::SetReal,
                legal,
                s,
                expect,
                &format!("vr {:?} values {:?} nvr {}", r.vrs, r.values, r.nvr),
            )?;
            // the inputs set: all on success, else those before the refused
            // value (which a parameter the model refuses makes uncertain)
            if let (true, Some(vrs)) = (legal, r.read()) {
                let ctm = st == St::ContinuousTimeMode;
                let mut maybe = false;
                for (&vr, &x) in vrs.iter().zip(&r.values) {
                    if s == raw::FMI2_ERROR {
                        match classify_real(vr, x, st, &cfg) {
                            Elem::Bad => break,
                            Elem::MaybeBad => maybe = true,
                            _ => {}
                        }
                    }
                    if let Some(bit) = input_bit(vr) {
                        w.main.inputs.set(bit, x, maybe, w.main.me, ctm);
                    }
                }
            }
        }
        Action::SetInteger(a, values) => {
            let legal = w.main.allowed(F::SetInteger);
            let mut r = resolve(a, &info.ints, |i, _| values[i % values.len()], 0);
            let expect = match r.read() {
                _ if r.nvr == 0 => OK,
                Some(vrs) => combine(
                    vrs.iter()
                        .zip(&r.values)
                        .map(|(&v, &x)| classify_int(v, x, st)),
                ),
                None => ERROR,
            };
            let s = count(unsafe { (f.fmi2SetInteger)(c, r.vr_ptr(), r.nvr, r.value_ptr()) });
            settle(
                &mut w.main,
                F::SetInteger,
                legal,
                s,
                expect,
                &format!("vr {:?} values {:?} nvr {}", r.vrs, r.values, r.nvr),
            )?;
            // the parameters set: all on success, else those before the refused value
            if let (true, Some(vrs)) = (legal, r.read()) {
                for (&vr, &x) in vrs.iter().zip(&r.values) {
                    if s == raw::FMI2_ERROR && matches!(classify_int(vr, x, st), Elem::Bad) {
                        break;
                    }
                    w.main.inputs.cfg.set_integer(vr, x);
                }
            }
        }
        Action::SetBoolean(a, values) => {
            let legal = w.main.allowed(F::SetBoolean);
            let mut r = resolve(a, &[], |i, _| c_int::from(values[i % values.len()]), 0);
            let s = count(unsafe { (f.fmi2SetBoolean)(c, r.vr_ptr(), r.nvr, r.value_ptr()) });
            settle(&mut w.main, F::SetBoolean, legal, s, none_expect(&r), "")?;
        }
        Action::SetString(a) => {
            let legal = w.main.allowed(F::SetString);
            let text = c"text with %s and %n";
            let mut r = resolve(a, &[], |_, _| text.as_ptr(), ptr::null());
            let s = count(unsafe { (f.fmi2SetString)(c, r.vr_ptr(), r.nvr, r.value_ptr()) });
            settle(&mut w.main, F::SetString, legal, s, none_expect(&r), "")?;
        }
        Action::GetFmuState(slot) => {
            let legal = w.main.allowed(F::GetFmuState);
            let content = slot_content(slot, &w.main, w.foreign);
            let mut cell: raw::Fmi2FmuState = content.unwrap_or(0) as raw::Fmi2FmuState;
            let p = if content.is_some() {
                &mut cell as *mut _
            } else {
                ptr::null_mut()
            };
            let snap = w.main.snap();
            let s = count(unsafe { (f.fmi2GetFMUstate)(c, p) });
            settle(
                &mut w.main,
                F::GetFmuState,
                legal,
                s,
                if content.is_some() { OK } else { ERROR },
                &format!("{slot:?}"),
            )?;
            if legal && s == raw::FMI2_OK {
                let ptr = cell as usize;
                if ptr == 0 {
                    return Err("fmi2GetFMUstate returned OK and a NULL state".into());
                }
                match (content, w.main.live(ptr)) {
                    (Some(old), Some(i)) if old == ptr => w.main.snaps[i].1 = snap,
                    (_, Some(_)) => {
                        return Err(format!(
                            "fmi2GetFMUstate handed out the live state {ptr:#x} again"
                        ))
                    }
                    (_, None) => {
                        w.main.stale.retain(|&p| p != ptr);
                        w.main.snaps.push((ptr, snap));
                    }
                }
            }
        }
        Action::SetFmuState(r) => {
            let legal = w.main.allowed(F::SetFmuState);
            let ptr = state_ptr(r, &w.main, w.foreign);
            let live = w.main.live(ptr);
            let s = count(unsafe { (f.fmi2SetFMUstate)(c, ptr as raw::Fmi2FmuState) });
            settle(
                &mut w.main,
                F::SetFmuState,
                legal,
                s,
                if live.is_some() { OK } else { ERROR },
                &format!("{r:?}"),
            )?;
            if let (true, raw::FMI2_OK, Some(i)) = (legal, s, live) {
                let snap = w.main.snaps[i].1;
                w.main.restore(snap);
            }
        }
        Action::FreeFmuState(slot) => {
            let legal = w.main.allowed(F::FreeFmuState);
            let content = slot_content(slot, &w.main, w.foreign);
            let mut cell: raw::Fmi2FmuState = content.unwrap_or(0) as raw::Fmi2FmuState;
            let p = if content.is_some() {
                &mut cell as *mut _
            } else {
                ptr::null_mut()
            };
            let expect = match content {
                None => ERROR,
                Some(0) => OK,
                Some(ptr) if w.main.live(ptr).is_some() => OK,
                Some(_) => ERROR,
            };
            let s = count(unsafe { (f.fmi2FreeFMUstate)(c, p) });
            settle(
                &mut w.main,
                F::FreeFmuState,
                legal,
                s,
                expect,
                &format!("{slot:?}"),
            )?;
            if let (true, raw::FMI2_OK, Some(ptr)) = (legal, s, content) {
                if !cell.is_null() {
                    return Err("fmi2FreeFMUstate did not set *FMUstate to NULL".into());
                }
                if let Some(i) = w.main.live(ptr) {
                    w.main.snaps.remove(i);
                    w.main.stale.push(ptr);
                }
            }
        }
        Action::SerializedSize(r, null) => {
            let legal = w.main.allowed(F::SerializedFmuStateSize);
            let ptr = state_ptr(r, &w.main, w.foreign);
            let mut size = 12345usize;
            let p = if *null {
                ptr::null_mut()
            } else {
                &mut size as *mut usize
            };
            let expect = if !*null && w.main.live(ptr).is_some() {
                OK
            } else {
                ERROR
            };
            let s =
                count(unsafe { (f.fmi2SerializedFMUstateSize)(c, ptr as raw::Fmi2FmuState, p) });
            settle(
                &mut w.main,
                F::SerializedFmuStateSize,
                legal,
                s,
                expect,
                &format!("{r:?}"),
            )?;
            if legal && s == raw::FMI2_OK && !(1..1 << 20).contains(&size) {
                return Err(format!("implausible serialized size {size}"));
            }
        }
        Action::Serialize(r, buffer) => {
            let legal = w.main.allowed(F::SerializeFmuState);
            let ptr = state_ptr(r, &w.main, w.foreign);
            let live = w.main.live(ptr).is_some();
            // the size the FMU needs (asked without counting it as fuzzing)
            let mut needed = 0usize;
            if live && legal {
                let s = count(unsafe {
                    (f.fmi2SerializedFMUstateSize)(c, ptr as raw::Fmi2FmuState, &mut needed)
                });
                settle(
                    &mut w.main,
                    F::SerializedFmuStateSize,
                    true,
                    s,
                    OK,
                    "size for serialize",
                )?;
            }
            let (size, null) = match buffer {
                Buffer::Exact => (needed, false),
                Buffer::Larger(extra) => (needed + *extra as usize, false),
                Buffer::Smaller(i) => (i.index(needed.max(1)), false),
                Buffer::Null(n) => (*n as usize, true),
            };
            let guard = 0xA5u8;
            let mut bytes = vec![guard; if null { 0 } else { size } + 64];
            let p = if null {
                ptr::null_mut()
            } else {
                bytes.as_mut_ptr().cast::<c_char>()
            };
            let expect = if !null && live && legal && size >= needed {
                OK
            } else {
                ERROR
            };
            let s =
                count(unsafe { (f.fmi2SerializeFMUstate)(c, ptr as raw::Fmi2FmuState, p, size) });
            settle(
                &mut w.main,
                F::SerializeFmuState,
                legal,
                s,
                expect,
                &format!("{r:?} {buffer:?} needed {needed}"),
            )?;
            let written_limit = if s == raw::FMI2_OK { needed } else { 0 };
            if !null {
                if let Some(i) = bytes[written_limit..].iter().position(|&b| b != guard) {
                    return Err(format!(
                        "fmi2SerializeFMUstate wrote byte {} past {written_limit} (size {size})",
                        written_limit + i
                    ));
                }
            }
            if legal && s == raw::FMI2_OK {
                bytes.truncate(needed);
                let snap = w.main.live(ptr).map(|i| w.main.snaps[i].1);
                let extreme = snap.is_none_or(|s| s.extreme);
                if w.stash.len() < 16 {
                    w.stash.push((bytes, extreme, snap.map(|s| s.inputs)));
                }
            }
        }
        Action::Deserialize(source, slot) => {
            let legal = w.main.allowed(F::DeSerializeFmuState);
            let content = slot_content(slot, &w.main, w.foreign);
            let mut cell: raw::Fmi2FmuState = content.unwrap_or(0) as raw::Fmi2FmuState;
            let p = if content.is_some() {
                &mut cell as *mut _
            } else {
                ptr::null_mut()
            };
            let stash = |i: &Index| w.stash[i.index(w.stash.len())].clone();
            let (data, size, null, pristine, extreme, inputs) = match source {
                Bytes::Valid(i) => {
                    let (b, extreme, inputs) = stash(i);
                    let n = b.len();
                    (b, n, false, true, extreme, inputs)
                }
                Bytes::Mutated(i, m) => {
                    let (original, extreme, inputs) = stash(i);
                    let b = mutate(original.clone(), m);
                    let n = b.len();
                    let same = b == original;
                    (b, n, false, same, extreme || !same, inputs.filter(|_| same))
                }
                Bytes::Random(b) => (b.clone(), b.len(), false, false, true, None),
                Bytes::Null(n) => (Vec::new(), *n as usize, true, false, true, None),
                Bytes::Empty => (vec![0u8; 1], 0, false, false, true, None),
            };
            let me = w.main.me;
            let header = decode_header(&data[..size.min(data.len())]).filter(|_| !null);
            let decoded =
                header.and_then(|(code, t, l)| St::from_code(code, me).map(|st| (st, t, l)));
            let expect = match (content, decoded) {
                (None, _) | (_, None) => ERROR,
                (Some(_), Some(_)) if pristine => OK,
                (Some(_), Some(_)) => OK | ERROR,
            };
            let bp = if null {
                ptr::null()
            } else {
                data.as_ptr().cast::<c_char>()
            };
            let s = count(unsafe { (f.fmi2DeSerializeFMUstate)(c, bp, size, p) });
            let log = w.main.env.log.lock().unwrap().clone();
            settle(
                &mut w.main,
                F::DeSerializeFmuState,
                legal,
                s,
                expect,
                &format!("{source:?} {slot:?} header {header:?}"),
            )?;
            // a state of the other interface, StepInProgress or Fatal: refused as such
            let interface = if me {
                "Model Exchange"
            } else {
                "Co-Simulation"
            };
            let reason = format!("it holds no state a {interface} instance can continue from");
            if legal
                && content.is_some()
                && header.is_some()
                && decoded.is_none()
                && !log.iter().any(|m| m.text.contains(&reason))
            {
                return Err(format!(
                    "fmi2DeSerializeFMUstate of a state with code {:?} into a {interface} \
                         instance: not refused with \"{reason}\": {log:?}",
                    header.map(|h| h.0)
                ));
            }
            if legal && s == raw::FMI2_OK {
                let (st, time, last) = decoded.expect("checked");
                if !(time.is_finite() && last.is_finite()) {
                    return Err(format!(
                        "fmi2DeSerializeFMUstate accepted a state with time = {time}, \
                         lastSuccessfulTime = {last}"
                    ));
                }
                let snap = Snap {
                    st,
                    time,
                    last,
                    extreme,
                    inputs: inputs.map_or_else(InputBits::unknown, InputBits::deserialized),
                    x: None,
                };
                let ptr = cell as usize;
                match (content, w.main.live(ptr)) {
                    (Some(old), Some(i)) if old == ptr => w.main.snaps[i].1 = snap,
                    (_, Some(_)) => {
                        return Err(format!(
                            "fmi2DeSerializeFMUstate handed out the live state {ptr:#x} again"
                        ))
                    }
                    (_, None) => {
                        w.main.stale.retain(|&p| p != ptr);
                        w.main.snaps.push((ptr, snap));
                    }
                }
            }
        }
        Action::GetDirectionalDerivative(unknown, known) => {
            let legal = w.main.allowed(F::GetDirectionalDerivative);
            let mut u = resolve(unknown, &info.reals, |_, _| SENTINEL, SENTINEL);
            let mut k = resolve(known, &info.inputs, |_, _| 1.0, 1.0);
            let s = count(unsafe {
                (f.fmi2GetDirectionalDerivative)(
                    c,
                    u.vr_ptr(),
                    u.nvr,
                    k.vr_ptr(),
                    k.nvr,
                    k.value_ptr(),
                    u.value_ptr(),
                )
            });
            // providesDirectionalDerivative = false: refused
            settle(
                &mut w.main,
                F::GetDirectionalDerivative,
                legal,
                s,
                ERROR,
                "",
            )?;
            check_sentinels(&u.values, 0, |_| SENTINEL, "fmi2GetDirectionalDerivative")?;
        }
        Action::SetRealInputDerivatives(a, orders, values, order_null) => {
            let legal = w.main.allowed(F::SetRealInputDerivatives);
            let mut r = resolve(a, &info.inputs, |i, _| values[i % values.len()], 0.0);
            let order: Vec<c_int> = (0..r.vrs.len().max(1))
                .map(|i| orders[i % orders.len()])
                .collect();
            let order_ptr = if *order_null || r.read().is_none() {
                ptr::null()
            } else {
                order.as_ptr()
            };
            let expect = match r.read() {
                _ if r.nvr == 0 => OK,
                None => ERROR,
                _ if order_ptr.is_null() => ERROR,
                Some(vrs) => {
                    let cfg = w.main.inputs.cfg;
                    combine(vrs.iter().zip(&r.values).zip(&order).map(|((&v, &x), &o)| {
                        let good = info
                            .real(v)
                            .is_some_and(|v| v.causality == Causality::Input)
                            && o == 1
                            // finite, and within the ±1e12 that inputs may take
                            && x.abs() <= 1e12;
                        // an input not read may only stay where it is
                        match input_bit(v).filter(|_| good && x != 0.0) {
                            _ if !good => Elem::Bad,
                            Some(bit) => match cfg.refuses(bit) {
                                Some(true) => Elem::Bad,
                                None => Elem::MaybeBad,
                                Some(false) => Elem::Good,
                            },
                            None => Elem::Good,
                        }
                    }))
                }
            };
            w.main.extreme |= extreme(&r);
            if let (true, Some(vrs), false) = (legal, r.read(), order_ptr.is_null()) {
                for bit in vrs.iter().filter_map(|&vr| input_bit(vr)) {
                    w.main.inputs.ramped |= 1 << bit;
                }
            }
            let s = count(unsafe {
                (cs_functions().fmi2SetRealInputDerivatives)(
                    c,
                    r.vr_ptr(),
                    r.nvr,
                    order_ptr,
                    r.value_ptr(),
                )
            });
            settle(
                &mut w.main,
                F::SetRealInputDerivatives,
                legal,
                s,
                expect,
                &format!(
                    "vr {:?} order {order:?} values {:?} nvr {}",
                    r.vrs, r.values, r.nvr
                ),
            )?;
        }
        Action::GetRealOutputDerivatives(a, order_null) => {
            let legal = w.main.allowed(F::GetRealOutputDerivatives);
            let mut r = resolve(a, &info.reals, |_, _| SENTINEL, SENTINEL);
            let order = vec![1 as c_int; r.vrs.len().max(1)];
            let order_ptr = if *order_null || r.read().is_none() {
                ptr::null()
            } else {
                order.as_ptr()
            };
            let s = count(unsafe {
                (cs_functions().fmi2GetRealOutputDerivatives)(
                    c,
                    r.vr_ptr(),
                    r.nvr,
                    order_ptr,
                    r.value_ptr(),
                )
            });
            // maxOutputDerivativeOrder = 0: refused
            settle(
                &mut w.main,
                F::GetRealOutputDerivatives,
                legal,
                s,
                ERROR,
                "",
            )?;
            check_sentinels(&r.values, 0, |_| SENTINEL, "fmi2GetRealOutputDerivatives")?;
        }
        Action::DoStep(t, h, no_prior) => {
            let legal = w.main.allowed(F::DoStep);
            let now = w.main.time;
            let current = t.resolve(now);
            let tolerance = 1e-9 * now.abs().max(1.0);
            let bad_h = !(h.is_finite() && *h > 0.0);
            let offset = (current - now).abs();
            let out_of_order = !current.is_finite() || offset.is_nan() || offset > tolerance;
            let past_stop = w
                .main
                .stop
                .is_some_and(|stop| current + h > stop + 1e-9 * stop.abs().max(1.0));
            let expect = if bad_h || out_of_order || past_stop {
                ERROR
            } else {
                OK | WARNING | DISCARD
            };
            w.main.extreme |= *h > 1e3;
            let s = count(unsafe {
                (cs_functions().fmi2DoStep)(c, current, *h, c_int::from(*no_prior))
            });
            settle(
                &mut w.main,
                F::DoStep,
                legal,
                s,
                expect,
                &format!("t = {current} (model {now}), h = {h}"),
            )?;
            if legal {
                match s {
                    raw::FMI2_OK | raw::FMI2_WARNING => {
                        w.main.time = current + h;
                        w.main.last = w.main.time;
                        // inputs with a derivative moved along their ramps
                        w.main.inputs.unsure |= w.main.inputs.ramped;
                        w.main.x = None;
                    }
                    raw::FMI2_DISCARD => {
                        w.main.st = St::StepFailed;
                        w.main.last = current;
                    }
                    _ => {}
                }
            }
        }
        Action::CancelStep => {
            let legal = w.main.allowed(F::CancelStep);
            let s = count(unsafe { (cs_functions().fmi2CancelStep)(c) });
            settle(&mut w.main, F::CancelStep, legal, s, ERROR, "")?;
        }
        Action::GetStatus(which, kind, null) => {
            let valid_kind = (0..=3).contains(kind);
            let (function, s, expect, value) = unsafe {
                let mut int: c_int = -77;
                let mut real: f64 = SENTINEL;
                let mut string: *const c_char = 7usize as *const c_char;
                let k = *kind;
                let answer = |available: bool| if available { OK } else { DISCARD };
                let (function, s, available) = match which {
                    0 => (
                        F::GetStatus,
                        (cs_functions().fmi2GetStatus)(
                            c,
                            k,
                            if *null { ptr::null_mut() } else { &mut int },
                        ),
                        false,
                    ),
                    1 => (
                        F::GetRealStatus,
                        (cs_functions().fmi2GetRealStatus)(
                            c,
                            k,
                            if *null { ptr::null_mut() } else { &mut real },
                        ),
                        k == raw::FMI2_LAST_SUCCESSFUL_TIME,
                    ),
                    2 => (
                        F::GetIntegerStatus,
                        (cs_functions().fmi2GetIntegerStatus)(
                            c,
                            k,
                            if *null { ptr::null_mut() } else { &mut int },
                        ),
                        false,
                    ),
                    3 => (
                        F::GetBooleanStatus,
                        (cs_functions().fmi2GetBooleanStatus)(
                            c,
                            k,
                            if *null { ptr::null_mut() } else { &mut int },
                        ),
                        k == raw::FMI2_TERMINATED,
                    ),
                    _ => (
                        F::GetStringStatus,
                        (cs_functions().fmi2GetStringStatus)(
                            c,
                            k,
                            if *null { ptr::null_mut() } else { &mut string },
                        ),
                        false,
                    ),
                };
                let expect = if *null || !valid_kind {
                    ERROR
                } else {
                    answer(available)
                };
                (function, count(s), expect, (int, real))
            };
            let legal = w.main.allowed(function);
            settle(
                &mut w.main,
                function,
                legal,
                s,
                expect,
                &format!("kind {kind}"),
            )?;
            if legal && s == raw::FMI2_OK {
                match function {
                    F::GetRealStatus => {
                        let expected = w.main.last;
                        if value.1.to_bits() != expected.to_bits()
                            && !(value.1.is_nan() && expected.is_nan())
                        {
                            return Err(format!(
                                "lastSuccessfulTime = {} but the model says {expected}",
                                value.1
                            ));
                        }
                    }
                    F::GetBooleanStatus
                        if value.0 != raw::FMI2_FALSE && value.0 != raw::FMI2_TRUE =>
                    {
                        return Err(format!("fmi2Terminated = {} is no fmi2Boolean", value.0));
                    }
                    _ => {}
                }
            }
        }
        Action::EnterEventMode => {
            let legal = w.main.allowed(F::EnterEventMode);
            let s = count(unsafe { (me_functions().fmi2EnterEventMode)(c) });
            settle(&mut w.main, F::EnterEventMode, legal, s, OK, "")?;
            if legal && s == raw::FMI2_OK {
                w.main.st = St::EventMode;
            }
        }
        Action::EnterContinuousTimeMode => {
            let legal = w.main.allowed(F::EnterContinuousTimeMode);
            let s = count(unsafe { (me_functions().fmi2EnterContinuousTimeMode)(c) });
            settle(&mut w.main, F::EnterContinuousTimeMode, legal, s, OK, "")?;
            if legal && s == raw::FMI2_OK {
                w.main.st = St::ContinuousTimeMode;
            }
        }
        Action::NewDiscreteStates(null) => {
            let legal = w.main.allowed(F::NewDiscreteStates);
            let garbage = 7;
            let mut event = raw::Fmi2EventInfo {
                new_discrete_states_needed: garbage,
                terminate_simulation: garbage,
                nominals_of_continuous_states_changed: garbage,
                values_of_continuous_states_changed: garbage,
                next_event_time_defined: garbage,
                next_event_time: SENTINEL,
            };
            let p = if *null {
                ptr::null_mut()
            } else {
                &mut event as *mut _
            };
            let s = count(unsafe { (me_functions().fmi2NewDiscreteStates)(c, p) });
            settle(
                &mut w.main,
                F::NewDiscreteStates,
                legal,
                s,
                if *null { ERROR } else { OK },
                "",
            )?;
            if legal && s == raw::FMI2_OK {
                // no discrete states, no time events: the iteration ends at once
                let flags = [
                    event.new_discrete_states_needed,
                    event.terminate_simulation,
                    event.nominals_of_continuous_states_changed,
                    event.values_of_continuous_states_changed,
                    event.next_event_time_defined,
                ];
                if flags
                    .iter()
                    .any(|&b| b != raw::FMI2_FALSE && b != raw::FMI2_TRUE)
                    || event.new_discrete_states_needed != raw::FMI2_FALSE
                    || event.terminate_simulation != raw::FMI2_FALSE
                    || event.next_event_time_defined != raw::FMI2_FALSE
                {
                    return Err(format!("fmi2NewDiscreteStates returned {event:?}"));
                }
            }
        }
        Action::CompletedIntegratorStep(no_prior, enter_null, terminate_null) => {
            let legal = w.main.allowed(F::CompletedIntegratorStep);
            let (mut enter, mut terminate) = (7, 7);
            let pe = if *enter_null {
                ptr::null_mut()
            } else {
                &mut enter as *mut _
            };
            let pt = if *terminate_null {
                ptr::null_mut()
            } else {
                &mut terminate as *mut _
            };
            let s = count(unsafe {
                (me_functions().fmi2CompletedIntegratorStep)(c, c_int::from(*no_prior), pe, pt)
            });
            // (the model checks strain and contact here, and may warn)
            let expect = if *enter_null || *terminate_null {
                ERROR
            } else {
                OK | WARNING
            };
            settle(
                &mut w.main,
                F::CompletedIntegratorStep,
                legal,
                s,
                expect,
                "",
            )?;
            if legal && s <= raw::FMI2_WARNING && (enter, terminate) != (0, 0) {
                return Err(format!(
                    "fmi2CompletedIntegratorStep: enterEventMode = {enter}, terminateSimulation = {terminate}"
                ));
            }
        }
        Action::SetTime(t, h) => {
            let legal = w.main.allowed(F::SetTime);
            let time = t.resolve(w.main.time) + h;
            let s = count(unsafe { (me_functions().fmi2SetTime)(c, time) });
            settle(
                &mut w.main,
                F::SetTime,
                legal,
                s,
                if time.is_finite() { OK } else { ERROR },
                &format!("time = {time}"),
            )?;
            if legal && s == raw::FMI2_OK {
                w.main.time = time;
            }
        }
        Action::SetContinuousStates(a, pick) => {
            let legal = w.main.allowed(F::SetContinuousStates);
            let nx = info.nominals.len();
            let x = match pick {
                StatePick::Euler(h) => w.main.x_read + h * w.main.dx_read,
                StatePick::Scale(d) => w.main.x_read * (1.0 + d),
                StatePick::Value(v) => *v,
            };
            let arg = MeArg::new(a, nx, x);
            // a state no physical value is near is discarded, and not taken
            let expect = if !arg.valid {
                ERROR
            } else if nx > 0 && !usable(x) {
                DISCARD
            } else {
                OK
            };
            let s = count(unsafe { (me_functions().fmi2SetContinuousStates)(c, arg.ptr(), arg.n) });
            settle(
                &mut w.main,
                F::SetContinuousStates,
                legal,
                s,
                expect,
                &format!("x = {x} {a:?}"),
            )?;
            if legal && s == raw::FMI2_OK && nx > 0 {
                w.main.x = Some(x);
                w.main.extreme |= is_extreme(x);
            }
        }
        Action::GetDerivatives(a) | Action::GetEventIndicators(a) => {
            let derivatives = matches!(action, Action::GetDerivatives(_));
            let (function, n, what) = if derivatives {
                (F::GetDerivatives, info.nominals.len(), "derivative")
            } else {
                (F::GetEventIndicators, info.ni, "event indicator")
            };
            let legal = w.main.allowed(function);
            let mut arg = MeArg::new(a, n, SENTINEL);
            let expect = if arg.valid {
                w.main.inputs.evaluation(w.main.inputs.tracks())
            } else {
                ERROR
            };
            let p = arg.ptr_mut();
            let s = count(unsafe {
                if derivatives {
                    (me_functions().fmi2GetDerivatives)(c, p, arg.n)
                } else {
                    (me_functions().fmi2GetEventIndicators)(c, p, arg.n)
                }
            });
            settle(&mut w.main, function, legal, s, expect, &format!("{a:?}"))?;
            arg.check(legal && s <= raw::FMI2_WARNING, &function.c_name())?;
            if legal && s <= raw::FMI2_WARNING {
                for (i, &v) in arg.values[..n].iter().enumerate() {
                    check_output(&format!("{what} {i}"), v, w)?;
                }
                if derivatives && n > 0 {
                    w.main.dx_read = arg.values[0];
                }
            }
        }
        Action::GetContinuousStates(a) => {
            let legal = w.main.allowed(F::GetContinuousStates);
            let nx = info.nominals.len();
            let mut arg = MeArg::new(a, nx, SENTINEL);
            let p = arg.ptr_mut();
            let s = count(unsafe { (me_functions().fmi2GetContinuousStates)(c, p, arg.n) });
            let expect = if arg.valid { OK } else { ERROR };
            settle(
                &mut w.main,
                F::GetContinuousStates,
                legal,
                s,
                expect,
                &format!("{a:?}"),
            )?;
            arg.check(legal && s == raw::FMI2_OK, "fmi2GetContinuousStates")?;
            if legal && s == raw::FMI2_OK && nx > 0 {
                let x = arg.values[0];
                check_output("state", x, w)?;
                if let Some(set) = w.main.x.filter(|set| set.to_bits() != x.to_bits()) {
                    return Err(format!(
                        "fmi2GetContinuousStates returned {x}, but the state set last is {set}"
                    ));
                }
                w.main.x_read = x;
            }
        }
        Action::GetNominals(a) => {
            let legal = w.main.allowed(F::GetNominalsOfContinuousStates);
            let nx = info.nominals.len();
            let mut arg = MeArg::new(a, nx, SENTINEL);
            let p = arg.ptr_mut();
            let s =
                count(unsafe { (me_functions().fmi2GetNominalsOfContinuousStates)(c, p, arg.n) });
            let expect = if arg.valid { OK } else { ERROR };
            settle(
                &mut w.main,
                F::GetNominalsOfContinuousStates,
                legal,
                s,
                expect,
                &format!("{a:?}"),
            )?;
            arg.check(
                legal && s == raw::FMI2_OK,
                "fmi2GetNominalsOfContinuousStates",
            )?;
            if legal && s == raw::FMI2_OK && arg.values[..nx] != info.nominals[..] {
                return Err(format!(
                    "nominals {:?}, but modelDescription.xml declares {:?}",
                    &arg.values[..nx],
                    info.nominals
                ));
            }
        }
        Action::Versions => {
            let platform = unsafe { CStr::from_ptr(count((f.fmi2GetTypesPlatform)())) };
            let version = unsafe { CStr::from_ptr(count((f.fmi2GetVersion)())) };
            if platform != c"default" || version != c"2.0" {
                return Err(format!("types platform {platform:?}, version {version:?}"));
            }
        }
        Action::NullComponent(n) => {
            let null = ptr::null_mut();
            let s = unsafe { null_call(&f, *n, null) };
            if let Some(s) = s {
                count(s);
                if s != raw::FMI2_ERROR {
                    return Err(format!(
                        "function #{n} with a NULL fmi2Component returned {s}"
                    ));
                }
            }
        }
        Action::Instantiate(spec) => instantiate(spec)?,
        Action::Sequence(actions) => {
            for a in actions {
                apply(a, w)?;
            }
        }
        Action::FreeAndReinstantiate(switch) => {
            let me = w.main.me != *switch;
            let old = std::mem::replace(&mut w.main, Inst::new("fuzz", me));
            // its FMU states die with it: their pointers become stale for the new instance
            w.main.stale = old
                .snaps
                .iter()
                .map(|(p, _)| *p)
                .chain(old.stale.iter().copied())
                .collect();
            drop(old);
        }
    }
    Ok(())
}

/// The number of functions taking an fmi2Component: 31 common and
/// Co-Simulation ones, 10 of Model Exchange.
const NULL_CALLS: u8 = 41;

/// Calls function `n` (of the [`NULL_CALLS`] taking an fmi2Component) with
/// component `c` and harmless other arguments.
unsafe fn null_call(f: &raw::Functions, n: u8, c: raw::Fmi2Component) -> Option<c_int> {
    let vr = [30u32];
    let mut real = [0.0f64];
    let mut int = [0 as c_int];
    let mut string = [ptr::null::<c_char>()];
    let mut state: raw::Fmi2FmuState = ptr::null_mut();
    let mut size = 0usize;
    let order = [1 as c_int];
    let bytes = [0 as c_char; 8];
    unsafe {
        Some(match n {
            0 => (f.fmi2SetDebugLogging)(c, 1, 0, ptr::null()),
            1 => {
                (f.fmi2FreeInstance)(c);
                return None;
            }
            2 => (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
            3 => (f.fmi2EnterInitializationMode)(c),
            4 => (f.fmi2ExitInitializationMode)(c),
            5 => (f.fmi2Terminate)(c),
            6 => (f.fmi2Reset)(c),
            7 => (f.fmi2GetReal)(c, vr.as_ptr(), 1, real.as_mut_ptr()),
            8 => (f.fmi2GetInteger)(c, vr.as_ptr(), 1, int.as_mut_ptr()),
            9 => (f.fmi2GetBoolean)(c, vr.as_ptr(), 1, int.as_mut_ptr()),
            10 => (f.fmi2GetString)(c, vr.as_ptr(), 1, string.as_mut_ptr()),
            11 => (f.fmi2SetReal)(c, vr.as_ptr(), 1, real.as_ptr()),
            12 => (f.fmi2SetInteger)(c, vr.as_ptr(), 1, int.as_ptr()),
            13 => (f.fmi2SetBoolean)(c, vr.as_ptr(), 1, int.as_ptr()),
            14 => (f.fmi2SetString)(c, vr.as_ptr(), 1, string.as_ptr()),
            15 => (f.fmi2GetFMUstate)(c, &mut state),
            16 => (f.fmi2SetFMUstate)(c, state),
            17 => (f.fmi2FreeFMUstate)(c, &mut state),
            18 => (f.fmi2SerializedFMUstateSize)(c, state, &mut size),
            19 => (f.fmi2SerializeFMUstate)(c, state, ptr::null_mut(), 0),
            20 => (f.fmi2DeSerializeFMUstate)(c, bytes.as_ptr(), bytes.len(), &mut state),
            21 => (f.fmi2GetDirectionalDerivative)(
                c,
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                real.as_ptr(),
                real.as_mut_ptr(),
            ),
            22 => (cs_functions().fmi2SetRealInputDerivatives)(
                c,
                vr.as_ptr(),
                1,
                order.as_ptr(),
                real.as_ptr(),
            ),
            23 => (cs_functions().fmi2GetRealOutputDerivatives)(
                c,
                vr.as_ptr(),
                1,
                order.as_ptr(),
                real.as_mut_ptr(),
            ),
            24 => (cs_functions().fmi2DoStep)(c, 0.0, 1e-3, 0),
            25 => (cs_functions().fmi2CancelStep)(c),
            26 => (cs_functions().fmi2GetStatus)(c, 0, int.as_mut_ptr()),
            27 => (cs_functions().fmi2GetRealStatus)(c, 2, real.as_mut_ptr()),
            28 => (cs_functions().fmi2GetIntegerStatus)(c, 0, int.as_mut_ptr()),
            29 => (cs_functions().fmi2GetBooleanStatus)(c, 3, int.as_mut_ptr()),
            30 => (cs_functions().fmi2GetStringStatus)(c, 0, string.as_mut_ptr()),
            _ => {
                let me = me_functions();
                let mut event = raw::Fmi2EventInfo::default();
                let (mut a, mut b) = (0, 0);
                match n {
                    31 => (me.fmi2EnterEventMode)(c),
                    32 => (me.fmi2NewDiscreteStates)(c, &mut event),
                    33 => (me.fmi2EnterContinuousTimeMode)(c),
                    34 => (me.fmi2CompletedIntegratorStep)(c, 1, &mut a, &mut b),
                    35 => (me.fmi2SetTime)(c, 0.0),
                    36 => (me.fmi2SetContinuousStates)(c, real.as_ptr(), 1),
                    37 => (me.fmi2GetDerivatives)(c, real.as_mut_ptr(), 1),
                    38 => (me.fmi2GetEventIndicators)(c, real.as_mut_ptr(), 1),
                    39 => (me.fmi2GetContinuousStates)(c, real.as_mut_ptr(), 1),
                    _ => (me.fmi2GetNominalsOfContinuousStates)(c, real.as_mut_ptr(), 1),
                }
            }
        })
    }
}

/// fmi2Instantiate with random arguments: refused (NULL) exactly when the
/// standard's conditions are not met, with a logged reason when there is a
/// logger; a created instance is checked and freed.
fn instantiate(spec: &Instantiation) -> Outcome {
    let f = functions();
    let env = Env::new();
    let name = match &spec.name {
        Name::Valid(s) => Some(CString::new(s.as_str()).unwrap()),
        Name::Null => None,
    };
    let guid = match spec.guid {
        0..=1 => Some(CString::new(achilles::GUID).unwrap()),
        2 => Some(CString::new("{00000000-0000-0000-0000-000000000000}").unwrap()),
        3 => Some(CString::new("").unwrap()),
        _ => None,
    };
    let resources = match spec.resources {
        0 => Some(CString::new(fmu().resource_uri()).unwrap()),
        1 => Some(CString::new("file:///nonexistent/%zz%/resources").unwrap()),
        2 => Some(CString::new("http://example.invalid/x").unwrap()),
        3 => Some(CString::new(vec![b'f', 0xff, 0xfe, b'%']).unwrap()),
        _ => None,
    };
    let callbacks = raw::Fmi2CallbackFunctions {
        logger: (spec.functions == 1).then_some(raw::harness_importer_logger as _),
        allocate_memory: Some(libc::calloc),
        free_memory: Some(libc::free),
        step_finished: None,
        component_environment: &*env as *const Env as *mut c_void,
    };
    let opt = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
    let functions = if spec.functions == 0 {
        ptr::null()
    } else {
        &callbacks as *const _
    };
    let component = count(unsafe {
        (f.fmi2Instantiate)(
            opt(&name),
            spec.fmu_type,
            opt(&guid),
            opt(&resources),
            functions,
            c_int::from(spec.visible),
            c_int::from(spec.logging_on),
        )
    });
    let me = spec.fmu_type == raw::FMI2_MODEL_EXCHANGE;
    let acceptable = spec.functions != 0
        && name.is_some()
        && (me || spec.fmu_type == raw::FMI2_CO_SIMULATION)
        && spec.guid <= 1;
    let messages = env.take();
    if acceptable == component.is_null() {
        return Err(format!(
            "fmi2Instantiate({spec:?}) returned {component:?}; log {messages:?}"
        ));
    }
    if component.is_null() {
        if spec.functions == 1 && !messages.iter().any(|m| m.category == "logStatusError") {
            return Err(format!(
                "fmi2Instantiate({spec:?}) refused without a logged reason"
            ));
        }
        return Ok(());
    }
    // the new instance works: one step (or one evaluation), one output
    let vr = info().by_name("tendon.force").vr;
    let mut y = SENTINEL;
    let mut dx = [SENTINEL; 2];
    let m = me_functions();
    let statuses = unsafe {
        [
            count((f.fmi2SetupExperiment)(component, 0, 0.0, 0.0, 0, 0.0)),
            count((f.fmi2EnterInitializationMode)(component)),
            count((f.fmi2ExitInitializationMode)(component)),
            count(if me {
                (m.fmi2EnterContinuousTimeMode)(component)
            } else {
                (cs_functions().fmi2DoStep)(component, 0.0, 1e-3, 0)
            }),
            count(if me {
                (m.fmi2GetDerivatives)(component, dx.as_mut_ptr(), dx.len())
            } else {
                raw::FMI2_OK
            }),
            count((f.fmi2GetReal)(component, &vr, 1, &mut y)),
        ]
    };
    unsafe { (f.fmi2FreeInstance)(count(component)) };
    if statuses.iter().any(|&s| s != raw::FMI2_OK) || !y.is_finite() || (me && !dx[0].is_finite()) {
        return Err(format!(
            "instance from fmi2Instantiate({spec:?}) gives {statuses:?}, tendon.force = {y}; log {:?}",
            env.take()
        ));
    }
    Ok(())
}

fn run_actions(me: bool, actions: &[Action]) -> Result<World, String> {
    let mut w = World::new(me);
    for (i, a) in actions.iter().enumerate() {
        apply(a, &mut w).map_err(|e| format!("action {i} {a:?}: {e}"))?;
    }
    // whatever was done to it from the instance under test, the other
    // instance's FMU state is still its own and intact
    let f = functions();
    let s = count(unsafe { (f.fmi2SetFMUstate)(w.other.c, w.foreign as raw::Fmi2FmuState) });
    let log = w.other.env.take();
    if s != raw::FMI2_OK || !log.is_empty() {
        return Err(format!(
            "the other instance's FMU state was damaged: {s}, {log:?}"
        ));
    }
    Ok(w)
}

// ---------------------------------------------------------------- property 1

#[test]
fn random_call_sequences_keep_the_state_machine_and_never_crash() {
    let start = std::time::Instant::now();
    let calls_before = CALLS.load(Ordering::Relaxed);
    let cases = AtomicU64::new(0);
    let mut runner = runner(1);
    // each case on an instance of Model Exchange (true) or Co-Simulation
    let strategy = any::<bool>().prop_flat_map(|me| {
        (
            Just(me),
            prop_oneof![
                prop::collection::vec(action(me), 1..600),
                prop::collection::vec(gentle_action(me), 1..2000),
            ],
        )
    });
    let result = runner.run(&strategy, |(me, actions)| {
        cases.fetch_add(1, Ordering::Relaxed);
        run_actions(me, &actions).map_err(TestCaseError::fail)?;
        Ok(())
    });
    let calls = CALLS.load(Ordering::Relaxed) - calls_before;
    println!(
        "fuzz_api: {} cases ({} run, with any shrinking), {calls} FMI calls, {:.1} s",
        runner.config().cases,
        cases.load(Ordering::Relaxed),
        start.elapsed().as_secs_f64()
    );
    if std::env::var("FUZZ_COVERAGE").is_ok() {
        print_coverage();
    }
    if let Err(e) = result {
        panic!("{e}");
    }
}

// ---------------------------------------------------------------- property 2: reset

/// A valid run: parameters, initialization, steps with inputs, all outputs read.
#[derive(Debug, Clone)]
struct ValidRun {
    integers: Vec<(usize, i32)>,
    reals: Vec<(usize, f64)>,
    start: f64,
    stop: Option<f64>,
    steps: Vec<ValidStep>,
    /// Saves the state before this step and restores it after the next one.
    rewind_at: Option<Index>,
}

#[derive(Debug, Clone)]
struct ValidStep {
    inputs: Vec<(Index, f64)>,
    derivatives: Vec<(Index, f64)>,
    h: f64,
}

fn valid_run() -> impl Strategy<Value = ValidRun> {
    let integers = prop::collection::vec(
        prop_oneof![
            (1..=3i32).prop_map(|v| ("drive", v)),
            (1..=21i32).prop_map(|v| ("preset", v)),
            (1..=3i32).prop_map(|v| ("tendon.alpha", v)),
            (1..=2i32).prop_map(|v| ("anthropometry", v)),
        ],
        0..4,
    );
    let reals = prop::collection::vec((any::<Index>(), 0.5..2.0f64), 0..4);
    let step = (
        prop::collection::vec((any::<Index>(), -1.0..1.0f64), 0..4),
        prop::collection::vec((any::<Index>(), -1.0..1.0f64), 0..3),
        prop_oneof![Just(1e-3), Just(1e-4), Just(0.01), Just(0.05), 1e-5..0.1f64],
    )
        .prop_map(|(inputs, derivatives, h)| ValidStep {
            inputs,
            derivatives,
            h,
        });
    (
        integers,
        reals,
        prop_oneof![Just(0.0), -1.0..1.0f64],
        prop::option::of(Just(1e6)),
        prop::collection::vec(step, 1..40),
        prop::option::of(any::<Index>()),
    )
        .prop_map(
            |(integers, reals, start, stop, steps, rewind_at)| ValidRun {
                integers: integers
                    .into_iter()
                    .map(|(name, v)| (info().vars.iter().position(|x| x.name == name).unwrap(), v))
                    .collect(),
                reals: reals
                    .into_iter()
                    .map(|(i, factor)| {
                        (
                            info().params_real[i.index(info().params_real.len())],
                            factor,
                        )
                    })
                    .collect(),
                start,
                stop,
                steps,
                rewind_at,
            },
        )
}

impl ValidRun {
    /// The inputs (bits) the run's drive reads: the last `drive` set, else
    /// auto's force (the run gives no input before fmi2ExitInitializationMode);
    /// geometry and F_CE's source at their start values.
    fn inputs(&self) -> Vec<usize> {
        let info = info();
        let drive = self
            .integers
            .iter()
            .rev()
            .find(|(i, _)| info.vars[*i].name == "drive")
            .map_or(1, |&(_, v)| v);
        let d = Wiring::default();
        (0..info.inputs.len())
            .filter(|&b| reads(&info.vars[info.inputs[b]].name, drive, d.geometry, d.source))
            .collect()
    }
}

/// A plausible value of input `v` from u in [-1, 1].
fn input_value(v: &Var, u: f64) -> f64 {
    let scale = match v.name.as_str() {
        "tendon.forceIn" | "muscle.activeForce" => 2000.0,
        "mtu.lengthChange" => 0.01,
        // (both sides of [0, 1]: the clamp and its warning)
        "muscle.excitation" => 1.2,
        n if n.starts_with("grf.") && n != "grf.torque" => 1000.0,
        "grf.torque" => 5.0,
        n if n.starts_with("cop.") || n.starts_with("ankle.") => 0.2,
        "foot.angle" => 1.0,
        "foot.omega" => 5.0,
        "foot.alpha" => 50.0,
        _ => 10.0,
    };
    let x = scale * u;
    match v.min {
        Some(m) if x < m => m + x.abs(),
        _ => x,
    }
}

/// Runs `run` on `c` (of Model Exchange if `me`) and records every status
/// and every value read, as bits.
fn trace(c: raw::Fmi2Component, me: bool, run: &ValidRun) -> Vec<u64> {
    if me {
        trace_me(c, run)
    } else {
        trace_cs(c, run)
    }
}

/// Parameters, experiment and initialization, as the valid runs of both
/// interfaces begin.
fn trace_setup(c: raw::Fmi2Component, run: &ValidRun, out: &mut Vec<u64>) {
    let f = functions();
    let info = info();
    let mut status = |s: c_int| out.push(count(s) as u64);
    unsafe {
        for &(i, v) in &run.integers {
            status((f.fmi2SetInteger)(c, &info.vars[i].vr, 1, &v));
        }
        for &(i, factor) in &run.reals {
            let v = &info.vars[i];
            let x = v.start.unwrap_or(1.0) * factor;
            status((f.fmi2SetReal)(c, &v.vr, 1, &x));
        }
        status((f.fmi2SetupExperiment)(
            c,
            0,
            0.0,
            run.start,
            c_int::from(run.stop.is_some()),
            run.stop.unwrap_or(0.0),
        ));
        status((f.fmi2EnterInitializationMode)(c));
        status((f.fmi2ExitInitializationMode)(c));
    }
}

/// Records all Real and Integer values (and the statuses of reading them).
fn trace_values(c: raw::Fmi2Component, out: &mut Vec<u64>) {
    let f = functions();
    let info = info();
    let reals: Vec<u32> = info.reals.iter().map(|&i| info.vars[i].vr).collect();
    let ints: Vec<u32> = info.ints.iter().map(|&i| info.vars[i].vr).collect();
    let mut values = vec![0.0; reals.len()];
    out.push(
        count(unsafe { (f.fmi2GetReal)(c, reals.as_ptr(), reals.len(), values.as_mut_ptr()) })
            as u64,
    );
    out.extend(values.iter().map(|x| x.to_bits()));
    let mut integers = vec![0; ints.len()];
    out.push(count(unsafe {
        (f.fmi2GetInteger)(c, ints.as_ptr(), ints.len(), integers.as_mut_ptr())
    }) as u64);
    out.extend(integers.iter().map(|&x| x as u64));
}

/// Model Exchange: an event iteration after initialization, then explicit
/// Euler steps with the inputs set in Continuous-Time Mode, or (for a step
/// with `derivatives`) in an event iteration before it.
fn trace_me(c: raw::Fmi2Component, run: &ValidRun) -> Vec<u64> {
    let f = functions();
    let m = me_functions();
    let info = info();
    let mut out = Vec::new();
    trace_setup(c, run, &mut out);
    let read = run.inputs();
    let event = |out: &mut Vec<u64>| {
        let mut e = raw::Fmi2EventInfo::default();
        out.push(count(unsafe { (m.fmi2NewDiscreteStates)(c, &mut e) }) as u64);
        out.extend([
            e.new_discrete_states_needed as u64,
            e.terminate_simulation as u64,
            e.nominals_of_continuous_states_changed as u64,
            e.values_of_continuous_states_changed as u64,
            e.next_event_time_defined as u64,
            e.next_event_time.to_bits(),
        ]);
    };
    event(&mut out);
    out.push(count(unsafe { (m.fmi2EnterContinuousTimeMode)(c) }) as u64);
    let nx = info.nominals.len();
    let rewind = run.rewind_at.as_ref().map(|i| i.index(run.steps.len()));
    let mut saved: raw::Fmi2FmuState = ptr::null_mut();
    let mut saved_t = run.start;
    let mut rewound = false;
    let mut t = run.start;
    let mut i = 0;
    while i < run.steps.len() {
        let step = &run.steps[i];
        unsafe {
            if rewind == Some(i) && !rewound {
                out.push(count((f.fmi2GetFMUstate)(c, &mut saved)) as u64);
                saved_t = t;
            }
            let at_event = !step.derivatives.is_empty();
            if at_event {
                out.push(count((m.fmi2EnterEventMode)(c)) as u64);
            }
            for (which, u) in &step.inputs {
                let v = &info.vars[info.inputs[read[which.index(read.len())]]];
                let x = input_value(v, *u);
                out.push(count((f.fmi2SetReal)(c, &v.vr, 1, &x)) as u64);
            }
            if at_event {
                event(&mut out);
                out.push(count((m.fmi2EnterContinuousTimeMode)(c)) as u64);
            }
            let mut x = vec![0.0; nx];
            out.push(count((m.fmi2GetContinuousStates)(c, x.as_mut_ptr(), nx)) as u64);
            let mut dx = vec![0.0; nx];
            out.push(count((m.fmi2GetDerivatives)(c, dx.as_mut_ptr(), nx)) as u64);
            out.push(count((m.fmi2SetTime)(c, t + step.h)) as u64);
            t += step.h;
            let next: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + step.h * d).collect();
            out.push(count((m.fmi2SetContinuousStates)(c, next.as_ptr(), nx)) as u64);
            let (mut enter, mut terminate) = (7, 7);
            out.push(count((m.fmi2CompletedIntegratorStep)(
                c,
                c_int::from(rewind.is_none()),
                &mut enter,
                &mut terminate,
            )) as u64);
            out.extend([enter as u64, terminate as u64]);
            let mut z = vec![0.0; info.ni];
            out.push(count((m.fmi2GetEventIndicators)(c, z.as_mut_ptr(), info.ni)) as u64);
            out.extend(x.iter().chain(&dx).chain(&z).map(|v| v.to_bits()));
            trace_values(c, &mut out);
            // back to the state saved before this step, and the step again
            if rewind == Some(i) && !rewound && !saved.is_null() {
                out.push(count((f.fmi2SetFMUstate)(c, saved)) as u64);
                t = saved_t;
                rewound = true;
                continue;
            }
        }
        i += 1;
    }
    if !saved.is_null() {
        unsafe { count((f.fmi2FreeFMUstate)(c, &mut saved)) };
    }
    out
}

/// Co-Simulation: communication steps with inputs and their derivatives.
fn trace_cs(c: raw::Fmi2Component, run: &ValidRun) -> Vec<u64> {
    let f = functions();
    let info = info();
    let mut out = Vec::new();
    trace_setup(c, run, &mut out);
    let read = run.inputs();
    let rewind = run.rewind_at.as_ref().map(|i| i.index(run.steps.len()));
    let mut saved: raw::Fmi2FmuState = ptr::null_mut();
    let mut saved_t = run.start;
    let mut rewound = false;
    let mut t = run.start;
    let mut i = 0;
    while i < run.steps.len() {
        let step = &run.steps[i];
        unsafe {
            if rewind == Some(i) && !rewound {
                out.push(count((f.fmi2GetFMUstate)(c, &mut saved)) as u64);
                saved_t = t;
            }
            for (which, u) in &step.inputs {
                let v = &info.vars[info.inputs[read[which.index(read.len())]]];
                let x = input_value(v, *u);
                out.push(count((f.fmi2SetReal)(c, &v.vr, 1, &x)) as u64);
            }
            for (which, u) in &step.derivatives {
                let v = &info.vars[info.inputs[read[which.index(read.len())]]];
                let x = input_value(v, *u) * 10.0;
                out.push(count((cs_functions().fmi2SetRealInputDerivatives)(
                    c, &v.vr, 1, &1, &x,
                )) as u64);
            }
            let s = count((cs_functions().fmi2DoStep)(c, t, step.h, 0));
            out.push(s as u64);
            if s <= raw::FMI2_WARNING {
                t += step.h;
            }
            trace_values(c, &mut out);
            let mut last = 0.0;
            out.push(count((cs_functions().fmi2GetRealStatus)(
                c,
                raw::FMI2_LAST_SUCCESSFUL_TIME,
                &mut last,
            )) as u64);
            out.push(last.to_bits());
            // back to the state saved before this step, and the step again
            if rewind == Some(i) && !rewound && !saved.is_null() {
                out.push(count((f.fmi2SetFMUstate)(c, saved)) as u64);
                t = saved_t;
                rewound = true;
                continue;
            }
        }
        i += 1;
    }
    if !saved.is_null() {
        unsafe { count((f.fmi2FreeFMUstate)(c, &mut saved)) };
    }
    out
}

#[test]
fn a_valid_run_after_reset_is_bit_identical_to_one_on_a_fresh_instance() {
    let start = std::time::Instant::now();
    let calls_before = CALLS.load(Ordering::Relaxed);
    let mut runner = runner(2);
    // the prefix and the valid run on an instance of Model Exchange (true) or Co-Simulation
    let strategy = any::<bool>().prop_flat_map(|me| {
        (
            Just(me),
            prop::collection::vec(action(me), 0..60),
            valid_run(),
        )
    });
    let result = runner.run(&strategy, |(me, prefix, run)| {
        let w = run_actions(me, &prefix).map_err(TestCaseError::fail)?;
        // (the prefix may have replaced the instance by one of the other interface)
        let me = w.main.me;
        let f = functions();
        let s = count(unsafe { (f.fmi2Reset)(w.main.c) });
        prop_assert_eq!(s, raw::FMI2_OK, "fmi2Reset after the prefix");
        w.main.env.take();
        let after_reset = trace(w.main.c, me, &run);
        let fresh = Inst::new("fresh", me);
        let reference = trace(fresh.c, me, &run);
        let differs = (0..reference.len().max(after_reset.len()))
            .find(|&i| after_reset.get(i) != reference.get(i));
        if let Some(i) = differs {
            let finding = format!(
                "after fmi2Reset the {} run differs at trace entry {i}: {} vs {} on a fresh instance",
                if me { "Model Exchange" } else { "Co-Simulation" },
                after_reset.get(i).map_or("nothing".into(), |v| format!("{v:#x}")),
                reference.get(i).map_or("nothing".into(), |v| format!("{v:#x}"))
            );
            return Err(TestCaseError::fail(finding));
        }
        // the valid run itself must have succeeded: exit initialization OK
        let n_params = run.integers.len() + run.reals.len();
        prop_assert!(reference[..n_params + 3].iter().all(|&s| s <= raw::FMI2_WARNING as u64),
            "valid set-up refused: {:?}", &reference[..n_params + 3]);
        Ok(())
    });
    println!(
        "reset property: {} cases, {} FMI calls, {:.1} s",
        runner.config().cases,
        CALLS.load(Ordering::Relaxed) - calls_before,
        start.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}

// ---------------------------------------------------------------- boundaries

#[test]
fn the_largest_accepted_nvr_is_read_and_one_more_is_refused() {
    let f = functions();
    let mut w = World::new(false);
    apply(&Action::Advance, &mut w).unwrap();
    apply(&Action::Advance, &mut w).unwrap();
    let n = 1usize << 20;
    let vr = info().by_name("tendon.force").vr;
    let vrs = vec![vr; n];
    let mut values = vec![SENTINEL; n];
    let s = count(unsafe { (f.fmi2GetReal)(w.main.c, vrs.as_ptr(), n, values.as_mut_ptr()) });
    assert_eq!(s, raw::FMI2_OK);
    assert!(values.iter().all(|x| x.is_finite() && *x != SENTINEL));
    let s = count(unsafe { (f.fmi2GetReal)(w.main.c, ptr::null(), n + 1, ptr::null_mut()) });
    assert_eq!(s, raw::FMI2_ERROR);
    let log = w.main.env.take();
    assert!(
        log.iter().any(|m| m.text.contains("implausibly large")),
        "{log:?}"
    );
}

// ---------------------------------------------------------------- bugs found
//
// Minimal reproducers of what the fuzzer found, all fixed: plain tests now,
// and the fuzzer fails on any of these findings too.

/// Byte offset of the model data field of variable `name` in a serialized
/// state (layout of `Achilles::serialize`: parameters and inputs in table
/// order; Integers 4 bytes, Real parameters 8, Real inputs 16 (value, rate)).
fn field_offset(name: &str) -> usize {
    let mut offset = MODEL_DATA;
    for v in &info().vars {
        if v.name == name {
            return offset;
        }
        offset += match (v.real, v.causality) {
            (_, Causality::Output) => 0,
            (false, _) => 4,
            (true, Causality::Input) => 16,
            (true, _) => 8,
        };
    }
    panic!("no variable {name}")
}

/// A serialized state of a fresh instance stepped once, with `edit` applied.
fn corrupted_state(edit: impl Fn(&mut Vec<u8>)) -> Result<(), String> {
    let fmu = common::open();
    let mut i = common::initializing(&fmu, "bug");
    i.exit_initialization_mode().unwrap();
    i.do_step(0.0, 1e-3).unwrap();
    let state = i.get_fmu_state().unwrap();
    let mut bytes = i.serialize_fmu_state(&state).unwrap();
    edit(&mut bytes);
    match i.deserialize_fmu_state(&bytes) {
        Err(_) => Ok(()),
        Ok(restored) => {
            i.set_fmu_state(&restored).unwrap();
            let inertia = common::get(&fmu, &mut i, "foot.inertia");
            let last = i.get_real_status_last_successful_time();
            let next = i.do_step(1e-3, 1e-3).map_err(|e| e.to_string());
            Err(format!(
                "accepted; then foot.inertia = {inertia}, lastSuccessfulTime {last:?}, \
                 fmi2DoStep(0.001, 0.001): {next:?}"
            ))
        }
    }
}

#[test]
fn a_serialized_state_with_a_nan_time_is_refused() {
    // restored, the instance can never step again: every
    // currentCommunicationPoint is refused as not following t = NaN
    corrupted_state(|b| b[HEADER_TIME..HEADER_TIME + 8].copy_from_slice(&f64::NAN.to_le_bytes()))
        .unwrap();
}

#[test]
fn a_serialized_state_with_a_negative_inertia_is_refused() {
    let at = field_offset("foot.inertia");
    corrupted_state(|b| b[at..at + 8].copy_from_slice(&(-1.0f64).to_le_bytes())).unwrap();
}

/// The non-finite outputs after: `tendon.lever` = `lever` and parameters
/// `params` in initialization mode, input tendon.forceIn = 100 N and
/// `inputs`, one step of 1 ms (whatever the statuses: a refusal is fine, a
/// non-finite output is not).
fn outputs_after(params: &[(&str, f64)], inputs: &[(&str, f64)], lever: i32) -> Vec<(String, f64)> {
    let fmu = common::open();
    let mut i = common::initializing(&fmu, "bug");
    common::set_int(&fmu, &mut i, "tendon.lever", lever);
    for (name, x) in params {
        let _ = i.set_real(&[common::vr(&fmu, name)], &[*x]);
    }
    let _ = i.exit_initialization_mode();
    let _ = i.set_real(&[common::vr(&fmu, "tendon.forceIn")], &[100.0]);
    for (name, x) in inputs {
        let _ = i.set_real(&[common::vr(&fmu, name)], &[*x]);
    }
    let _ = i.do_step(0.0, 1e-3);
    non_finite_outputs(&mut i)
}

/// The outputs of `i` that are not finite, by name.
fn non_finite_outputs(i: &mut harness::importer::Instance) -> Vec<(String, f64)> {
    info()
        .vars
        .iter()
        .filter(|v| v.real && v.causality == Causality::Output)
        .map(|v| {
            let mut y = [0.0];
            let _ = i.get_real(&[v.vr], &mut y);
            (v.name.clone(), y[0])
        })
        .filter(|(_, y)| !y.is_finite())
        .collect()
}

#[test]
fn a_denormal_damping_is_refused_or_harmless() {
    let bad = outputs_after(&[("muscle.b", f64::MIN_POSITIVE)], &[], 1);
    assert!(bad.is_empty(), "non-finite outputs: {bad:?}");
}

#[test]
fn a_denormal_tendon_stiffness_is_refused_or_harmless() {
    let bad = outputs_after(&[("tendon.k1", f64::MIN_POSITIVE)], &[], 1);
    assert!(bad.is_empty(), "non-finite outputs: {bad:?}");
}

#[test]
fn a_huge_finite_input_is_refused_or_harmless() {
    // under the force drive foot.com.ax is not read, so it is refused (drive = auto would
    // make it the inverse-dynamics drive): the original bug needs the drive that reads it
    let fmu = common::open();
    let mut i = common::initializing(&fmu, "huge");
    common::set_int(&fmu, &mut i, "drive", 3);
    let _ = i.set_real(&[common::vr(&fmu, "tendon.phi")], &[1.9634954084936207]);
    let _ = i.set_real(&[common::vr(&fmu, "foot.com.ax")], &[-f64::MAX]);
    let _ = i.exit_initialization_mode();
    let _ = i.do_step(0.0, 1e-3);
    let bad = non_finite_outputs(&mut i);
    assert!(
        bad.is_empty(),
        "inverse dynamics, non-finite outputs: {bad:?}"
    );

    let fmu = common::open();
    let mut i = common::initializing(&fmu, "force");
    common::set_int(&fmu, &mut i, "drive", 1);
    // in Initialization Mode the drive may still change: the refusal comes at its exit
    let _ = i.set_real(&[common::vr(&fmu, "foot.com.ax")], &[-f64::MAX]);
    assert!(i.exit_initialization_mode().is_err());
}

#[test]
fn a_degenerate_lever_is_refused_or_harmless() {
    // force drive: fmi2ExitInitializationMode checks the lever only for drive = inverseDynamics
    let bad = outputs_after(
        &[("heel.x", 0.0), ("heel.y", 0.0)],
        &[("grf.y", 800.0), ("cop.x", 0.075)],
        2,
    );
    let fmu = common::open();
    // inverse dynamics: outputs read in initialization mode, before the refusal
    let mut i = common::initializing(&fmu, "lever");
    common::set_int(&fmu, &mut i, "drive", 3);
    common::set_int(&fmu, &mut i, "tendon.lever", 2);
    for (name, x) in [
        ("heel.x", 0.0),
        ("heel.y", 0.0),
        ("grf.y", 700.0),
        ("cop.x", 0.15),
    ] {
        common::set(&fmu, &mut i, name, x);
    }
    let initial: Vec<(&str, f64)> = ["tendon.force", "mtu.displacement", "tendon.strain"]
        .into_iter()
        .map(|n| (n, common::get(&fmu, &mut i, n)))
        .filter(|(_, y)| !y.is_finite())
        .collect();
    assert!(
        bad.is_empty() && initial.is_empty(),
        "force drive after a step: {bad:?}; inverse dynamics in initialization mode: {initial:?}"
    );
}

/// The inputs a Model Exchange instance was given in Continuous-Time Mode
/// (which it interpolates between the times they were set at) are forgotten
/// by fmi2Reset, as by a fresh instance. Found by the reset property: the
/// layer's fmi2Reset re-instantiated the model but kept `Core::inputs`, so
/// that the input tracks of before the reset still moved the inputs of the
/// new run (fixed: `reset` makes new tracks).
#[test]
fn a_reset_model_exchange_instance_forgets_the_inputs_of_before() {
    let fmu = common::open();
    let force = |i: &mut harness::importer::Instance| {
        i.setup_experiment(None, 0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i.enter_continuous_time_mode().unwrap();
        i.set_time(2.0).unwrap();
        common::get(&fmu, i, "tendon.forceIn")
    };
    let mut i = fmu.instantiate_model_exchange("reset", true).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i.enter_continuous_time_mode().unwrap();
    common::set(&fmu, &mut i, "tendon.forceIn", 100.0);
    i.set_time(1.0).unwrap();
    common::set(&fmu, &mut i, "tendon.forceIn", 200.0);
    i.reset().unwrap();
    let after_reset = force(&mut i);
    let mut fresh = fmu.instantiate_model_exchange("fresh", true).unwrap();
    let reference = force(&mut fresh);
    // (300 N: the line through 100 N at t = 1 s... of before the reset, at t = 2 s)
    assert_eq!(
        after_reset, reference,
        "tendon.forceIn at t = 2 s after fmi2Reset, and on a fresh instance"
    );
}

/// A Model Exchange instance set to a deserialized FMU state goes on as set
/// to the live state it was serialized from. Found by reading the layer (not
/// by the fuzzer, which compares no values there): fmi2DeSerializeFMUstate
/// (fmi2/src/api/fmu_state.rs, `deserialize`) gives the state fresh input
/// tracks, which hold each input's *start value at t = 0* rather than the
/// restored value, so that the next value set in Continuous-Time Mode is
/// interpolated from there.
#[test]
fn a_deserialized_model_exchange_state_continues_as_the_live_one() {
    let fmu = common::open();
    let mut i = fmu.instantiate_model_exchange("tracks", true).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i.enter_continuous_time_mode().unwrap();
    i.set_time(5.0).unwrap();
    common::set(&fmu, &mut i, "tendon.forceIn", 500.0);
    let live = i.get_fmu_state().unwrap();
    let bytes = i.serialize_fmu_state(&live).unwrap();
    let restored = i.deserialize_fmu_state(&bytes).unwrap();
    let mut force_after = |state: &harness::importer::FmuState| {
        i.set_fmu_state(state).unwrap();
        i.set_time(5.001).unwrap();
        common::set(&fmu, &mut i, "tendon.forceIn", 510.0);
        i.set_time(5.002).unwrap();
        common::get(&fmu, &mut i, "tendon.forceIn")
    };
    // (live: 520 N, on the line through 500 N at 5 s and 510 N at 5.001 s;
    // deserialized: 510.1 N, on the line from the start value 0 N at t = 0)
    let (from_live, from_bytes) = (force_after(&live), force_after(&restored));
    assert_eq!(
        from_live, from_bytes,
        "tendon.forceIn at t = 5.002 s from the live and from the deserialized state"
    );
}
