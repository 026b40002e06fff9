//! A complete, valid example description shared by the integration tests.

#![allow(dead_code)]

use model_description::*;

/// 1-based indices of the example's variables, for ModelStructure references.
pub const TIME: u32 = 1;
pub const EXCITATION: u32 = 2;
pub const F_TENDON: u32 = 3;
pub const L_MT: u32 = 4;
pub const DER_L_MT: u32 = 5;
pub const K_TENDON: u32 = 6;
pub const MODE: u32 = 7;
pub const N_EVENTS: u32 = 8;
pub const ENABLED: u32 = 9;
pub const LABEL: u32 = 10;
pub const SLACK_RATIO: u32 = 11;
pub const PI: u32 = 12;

/// A variable with the given attributes and no description.
fn var(
    name: &str,
    vr: u32,
    causality: Option<Causality>,
    variability: Option<Variability>,
    initial: Option<Initial>,
    kind: VariableKind,
) -> ScalarVariable {
    ScalarVariable {
        name: name.into(),
        value_reference: vr,
        causality,
        variability,
        initial,
        kind,
        ..Default::default()
    }
}

/// An `<Unknown>` with dependencies and their kinds.
pub fn unknown(index: u32, deps: &[u32], kinds: &[&str]) -> Unknown {
    Unknown {
        index,
        dependencies: Some(deps.to_vec()),
        dependencies_kind: Some(kinds.iter().map(|k| k.to_string()).collect()),
    }
}

/// Every kind of variable, a unit with display units, an enumeration type, log categories,
/// a default experiment and a model structure with dependencies; passes `validate()`.
pub fn example() -> ModelDescription {
    use Causality::*;
    use Variability::*;
    let variables = vec![
        var(
            "time",
            0,
            Some(Independent),
            Some(Continuous),
            None,
            VariableKind::Real(RealAttributes {
                unit: Some("s".into()),
                ..Default::default()
            }),
        ),
        ScalarVariable {
            description: Some("neural excitation u(t)".into()),
            can_handle_multiple_set_per_time_instant: Some(false),
            ..var(
                "excitation",
                1,
                Some(Input),
                None,
                None,
                VariableKind::Real(RealAttributes {
                    declared_type: Some("Excitation".into()),
                    start: Some(0.0),
                    ..Default::default()
                }),
            )
        },
        ScalarVariable {
            description: Some("tendon force".into()),
            ..var(
                "F_tendon",
                2,
                Some(Output),
                Some(Continuous),
                Some(Initial::Calculated),
                VariableKind::Real(RealAttributes {
                    declared_type: Some("Force".into()),
                    display_unit: Some("kN".into()),
                    min: Some(0.0),
                    nominal: Some(1000.0),
                    ..Default::default()
                }),
            )
        },
        var(
            "l_mt",
            3,
            Some(Local),
            Some(Continuous),
            Some(Initial::Exact),
            VariableKind::Real(RealAttributes {
                quantity: Some("Length".into()),
                unit: Some("m".into()),
                display_unit: Some("mm".into()),
                min: Some(0.0),
                max: Some(1.0),
                start: Some(0.30000000000000004),
                reinit: Some(false),
                ..Default::default()
            }),
        ),
        var(
            "der(l_mt)",
            4,
            Some(Local),
            None,
            None,
            VariableKind::Real(RealAttributes {
                unit: Some("m/s".into()),
                derivative: Some(L_MT),
                unbounded: Some(false),
                relative_quantity: Some(false),
                ..Default::default()
            }),
        ),
        var(
            "k_tendon",
            5,
            Some(Parameter),
            Some(Fixed),
            Some(Initial::Exact),
            VariableKind::Real(RealAttributes {
                unit: Some("N/m".into()),
                min: Some(1e-300),
                start: Some(123456.789e3),
                ..Default::default()
            }),
        ),
        var(
            "mode",
            0,
            Some(Parameter),
            Some(Fixed),
            None,
            VariableKind::Enumeration(EnumerationAttributes {
                declared_type: "ContractionMode".into(),
                quantity: Some("Mode".into()),
                min: Some(1),
                max: Some(3),
                start: Some(2),
            }),
        ),
        var(
            "n_events",
            1,
            Some(Output),
            Some(Discrete),
            None,
            VariableKind::Integer(IntegerAttributes {
                declared_type: Some("Count".into()),
                quantity: Some("Count".into()),
                min: Some(0),
                max: Some(i32::MAX),
                start: None,
            }),
        ),
        var(
            "enabled",
            0,
            Some(Parameter),
            Some(Tunable),
            None,
            VariableKind::Boolean(BooleanAttributes {
                declared_type: Some("Flag".into()),
                start: Some(true),
            }),
        ),
        var(
            "label",
            0,
            Some(Parameter),
            Some(Fixed),
            None,
            VariableKind::String(StringAttributes {
                declared_type: None,
                start: Some("gastrocnemius & <Achilles> \"tendon\"".into()),
            }),
        ),
        var(
            "slack_ratio",
            6,
            Some(CalculatedParameter),
            Some(Fixed),
            Some(Initial::Calculated),
            VariableKind::Real(RealAttributes::default()),
        ),
        var(
            "pi",
            7,
            None,
            Some(Constant),
            None,
            VariableKind::Real(RealAttributes {
                start: Some(std::f64::consts::PI),
                ..Default::default()
            }),
        ),
    ];
    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: "Achilles example".into(),
        guid: "{3a0d8c2e-5b1f-4c7a-9e6d-2f4b8a1c0e93}".into(),
        description: Some("example with every kind of element".into()),
        author: Some("Achilles project".into()),
        version: Some("0.1.0".into()),
        copyright: Some("(c) 2024".into()),
        license: Some("Apache-2.0".into()),
        generation_tool: Some("model-description tests".into()),
        generation_date_and_time: Some("2024-05-01T12:00:00Z".into()),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(0),
        model_exchange: Some(ModelExchange {
            model_identifier: "achilles".into(),
            needs_execution_tool: Some(false),
            completed_integrator_step_not_needed: Some(true),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(false),
            can_serialize_fmu_state: Some(false),
            provides_directional_derivative: Some(false),
            source_files: None,
        }),
        co_simulation: Some(CoSimulation {
            model_identifier: "achilles".into(),
            needs_execution_tool: Some(false),
            can_handle_variable_communication_step_size: Some(true),
            can_interpolate_inputs: Some(false),
            max_output_derivative_order: Some(0),
            can_run_asynchronuously: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(false),
            can_serialize_fmu_state: Some(false),
            provides_directional_derivative: Some(false),
            source_files: Some(SourceFiles {
                files: vec![
                    SourceFile {
                        name: "lib.c".into(),
                    },
                    SourceFile {
                        name: "model/tendon.c".into(),
                    },
                ],
            }),
        }),
        unit_definitions: Some(UnitDefinitions {
            units: vec![
                Unit {
                    name: "N".into(),
                    base_unit: Some(BaseUnit {
                        kg: Some(1),
                        m: Some(1),
                        s: Some(-2),
                        ..Default::default()
                    }),
                    display_units: vec![DisplayUnit {
                        name: "kN".into(),
                        factor: Some(0.001),
                        offset: None,
                    }],
                },
                Unit {
                    name: "m".into(),
                    base_unit: Some(BaseUnit {
                        m: Some(1),
                        ..Default::default()
                    }),
                    display_units: vec![
                        DisplayUnit {
                            name: "mm".into(),
                            factor: Some(1000.0),
                            offset: Some(0.0),
                        },
                        DisplayUnit {
                            name: "cm".into(),
                            factor: Some(100.0),
                            offset: None,
                        },
                    ],
                },
                Unit {
                    name: "m/s".into(),
                    base_unit: Some(BaseUnit {
                        m: Some(1),
                        s: Some(-1),
                        ..Default::default()
                    }),
                    display_units: vec![],
                },
                Unit {
                    name: "N/m".into(),
                    base_unit: Some(BaseUnit {
                        kg: Some(1),
                        s: Some(-2),
                        ..Default::default()
                    }),
                    display_units: vec![],
                },
                Unit {
                    name: "s".into(),
                    base_unit: Some(BaseUnit {
                        s: Some(1),
                        ..Default::default()
                    }),
                    display_units: vec![],
                },
                Unit {
                    name: "degC".into(),
                    base_unit: Some(BaseUnit {
                        k: Some(1),
                        a: Some(0),
                        mol: Some(0),
                        cd: Some(0),
                        rad: Some(0),
                        factor: Some(1.0),
                        offset: Some(273.15),
                        ..Default::default()
                    }),
                    display_units: vec![],
                },
                Unit {
                    name: "1".into(),
                    base_unit: None,
                    display_units: vec![],
                },
            ],
        }),
        type_definitions: Some(TypeDefinitions {
            simple_types: vec![
                SimpleType {
                    name: "Force".into(),
                    description: Some("a force".into()),
                    kind: SimpleTypeKind::Real(RealType {
                        quantity: Some("Force".into()),
                        unit: Some("N".into()),
                        display_unit: Some("kN".into()),
                        relative_quantity: Some(false),
                        min: Some(-1e7),
                        max: Some(1e7),
                        nominal: Some(100.0),
                        unbounded: Some(false),
                    }),
                },
                SimpleType {
                    name: "Excitation".into(),
                    description: None,
                    kind: SimpleTypeKind::Real(RealType {
                        unit: Some("1".into()),
                        min: Some(0.0),
                        max: Some(1.0),
                        ..Default::default()
                    }),
                },
                SimpleType {
                    name: "Count".into(),
                    description: None,
                    kind: SimpleTypeKind::Integer(IntegerType {
                        quantity: Some("Count".into()),
                        min: Some(0),
                        max: None,
                    }),
                },
                SimpleType {
                    name: "Flag".into(),
                    description: None,
                    kind: SimpleTypeKind::Boolean,
                },
                SimpleType {
                    name: "Text".into(),
                    description: None,
                    kind: SimpleTypeKind::String,
                },
                SimpleType {
                    name: "ContractionMode".into(),
                    description: Some("how the muscle contracts".into()),
                    kind: SimpleTypeKind::Enumeration(EnumerationType {
                        quantity: Some("Mode".into()),
                        items: vec![
                            EnumerationItem {
                                name: "isometric".into(),
                                value: 1,
                                description: Some("constant length".into()),
                            },
                            EnumerationItem {
                                name: "concentric".into(),
                                value: 2,
                                description: None,
                            },
                            EnumerationItem {
                                name: "eccentric".into(),
                                value: 3,
                                description: None,
                            },
                        ],
                    }),
                },
            ],
        }),
        log_categories: Some(LogCategories {
            categories: vec![
                Category {
                    name: "logEvents".into(),
                    description: Some("events".into()),
                },
                Category {
                    name: "logStatusError".into(),
                    description: None,
                },
            ],
        }),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(1.5),
            tolerance: Some(1e-6),
            step_size: Some(0.001),
        }),
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: vec![
                unknown(F_TENDON, &[EXCITATION, L_MT], &["dependent", "dependent"]),
                Unknown {
                    index: N_EVENTS,
                    dependencies: Some(vec![]),
                    dependencies_kind: None,
                },
            ],
            derivatives: vec![unknown(
                DER_L_MT,
                &[EXCITATION, L_MT, K_TENDON],
                &["dependent", "dependent", "fixed"],
            )],
            initial_unknowns: vec![
                unknown(
                    F_TENDON,
                    &[EXCITATION, L_MT, K_TENDON],
                    &["dependent", "dependent", "dependent"],
                ),
                Unknown::new(DER_L_MT),
                Unknown {
                    index: N_EVENTS,
                    dependencies: Some(vec![]),
                    dependencies_kind: Some(vec![]),
                },
                unknown(SLACK_RATIO, &[K_TENDON], &["dependent"]),
            ],
        },
        fmi3: None,
        variable_index: VariableIndex::default(),
    }
}

/// Path of a file in `tests/fixtures/`.
pub fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// The Real attributes of the example variable `name` (panics if not a Real).
pub fn real_mut<'a>(md: &'a mut ModelDescription, name: &str) -> &'a mut RealAttributes {
    let v = md
        .model_variables
        .variables
        .iter_mut()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"));
    match &mut v.kind {
        VariableKind::Real(r) => r,
        other => panic!("{name} is {other:?}"),
    }
}

/// The variable `name` of `md`, mutably.
pub fn var_mut<'a>(md: &'a mut ModelDescription, name: &str) -> &'a mut ScalarVariable {
    md.model_variables
        .variables
        .iter_mut()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}
