//! `documentation/index.html` of each FMU: what the model is, its equations,
//! how to use it, and its variables, rendered from its variable table.

use achilles::variables;
use fmi2::table::{Causality, Description, Kind};
use std::fmt::Write as _;

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A table's rows as plain-text cells, `code` marked with backticks, rendered by
/// [`html_rows`] into `documentation/index.html` and by [`markdown_table`] into
/// docs/variables.md: one set of rows for both.
type Cells = Vec<Vec<String>>;

/// One `<tr>` per row; a backticked span becomes `<code>`.
fn html_rows(rows: &Cells) -> String {
    let mut out = String::new();
    for row in rows {
        out.push_str("<tr>");
        for cell in row {
            let _ = write!(out, "<td>{}</td>", html_cell(cell));
        }
        out.push_str("</tr>\n");
    }
    out
}

fn html_cell(cell: &str) -> String {
    let mut out = String::new();
    for (i, part) in escape(cell).split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            out.push_str(part);
        }
    }
    out
}

/// A Markdown table: `|` escaped, `<` outside code as an entity so that no cell
/// reads as HTML.
fn markdown_table(header: &[&str], rows: &Cells) -> String {
    let line = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
    let mut out = line(header.iter().map(|h| h.to_string()).collect());
    out += &line(header.iter().map(|_| "---".to_string()).collect());
    for row in rows {
        out += &line(row.iter().map(|c| markdown_cell(c)).collect());
    }
    out
}

fn markdown_cell(cell: &str) -> String {
    let cell = cell.replace('|', "\\|");
    let parts: Vec<String> = cell
        .split('`')
        .enumerate()
        .map(|(i, part)| match i % 2 {
            0 => part.replace('<', "&lt;"),
            _ => part.to_string(),
        })
        .collect();
    parts.join("`")
}

const VARIABLE_HEADER: [&str; 8] = [
    "name",
    "vr",
    "type",
    "causality",
    "variability",
    "unit",
    "start",
    "description",
];

fn variable_cells(table: &Description) -> Cells {
    let mut rows = Cells::new();
    for v in table.variables {
        let (ty, unit, start) = match v.kind {
            Kind::Real {
                unit,
                display_unit,
                start,
                ..
            } => (
                "Real",
                match (unit, display_unit) {
                    (Some(u), Some(d)) => format!("{u} (shown in {d})"),
                    (Some(u), None) => u.to_string(),
                    _ => String::new(),
                },
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            Kind::Integer { start, min, max } => {
                ("Integer", format!("{min}..{max}"), start.to_string())
            }
            Kind::Enumeration { type_name, start } => {
                ("Enumeration", type_name.to_string(), start.to_string())
            }
        };
        // (a calculated parameter has no start: the model computes it)
        let start = if v.causality == Causality::CalculatedParameter {
            "calculated".to_string()
        } else {
            start
        };
        rows.push(vec![
            format!("`{}`", v.name),
            v.vr.to_string(),
            ty.to_string(),
            v.causality.name().to_string(),
            v.variability.name().to_string(),
            unit,
            start,
            v.description.to_string(),
        ]);
    }
    rows
}

const ENUMERATION_HEADER: [&str; 3] = ["type", "what", "items (code name)"];

/// Every enumeration with its items' codes (fmi2SetInteger takes the code).
fn enumeration_cells(table: &Description) -> Cells {
    let mut rows = Cells::new();
    for e in table.enumerations {
        let items: Vec<String> = e
            .items
            .iter()
            .enumerate()
            .map(|(i, (name, _))| format!("{} `{name}`", i + 1))
            .collect();
        rows.push(vec![
            format!("`{}`", e.name),
            e.description.to_string(),
            items.join(", "),
        ]);
    }
    rows
}

/// The continuous states and event indicators (Model Exchange).
fn model_exchange_rows(table: &Description) -> String {
    let mut rows = String::new();
    for s in table.continuous_states {
        let _ = writeln!(
            rows,
            "<tr><td>state</td><td><code>{}</code>, derivative <code>{}</code></td></tr>",
            escape(s.state),
            escape(s.derivative)
        );
    }
    for (i, z) in table.event_indicators.iter().enumerate() {
        let _ = writeln!(
            rows,
            "<tr><td>event indicator {i}</td><td><code>{}</code>: {}</td></tr>",
            escape(z.name),
            escape(z.description)
        );
    }
    rows
}

const PRESET_HEADER: [&str; 6] = [
    "item",
    "name",
    "b [N.s/mm]",
    "k2 [N/mm]",
    "k1 [N/mm]",
    "l_AT0 [mm]",
];

fn preset_cells() -> Cells {
    let mut rows = Cells::new();
    for (i, p) in achilles::model::PRESETS.iter().enumerate() {
        rows.push(vec![
            (i as i32 + variables::PRESET_CUSTOM + 1).to_string(),
            format!("`{}`", p.name),
            (p.b * 1e-3).to_string(),
            (p.k2 * 1e-3).to_string(),
            (p.k1 * 1e-3).to_string(),
            format!("{:.1}", p.tendon_rest_length * 1e3),
        ]);
    }
    rows
}

const BODY: &str = r#"<h1>Achilles.fmu</h1>
<p>The human gastrocnemius muscle in series with the Achilles tendon, as an FMI 2.0 FMU
for Model Exchange and Co-Simulation (one binary, all 44 functions). A Hill-type muscle (contractile element F<sub>CE</sub>, damper b and
spring k2 in parallel) sits in series with the tendon spring k1. Model of the 2017 Warwick PhD
thesis on the foot and the Achilles tendon; equation numbers are the thesis'.</p>

<h2>Equations</h2>
<pre>
muscle (Eqn 4.10)   F = F_CE + b·dx2/dt + k2·x2
tendon (Eqn 4.11)   F = k1·δref·(max(x1 − x2, 0)/δref)^α,  δref = 1 mm,  α ∈ {1, 2, 3}
series (Eqn 4.9)    F_AT = F
lengths             l_GM = l_GM0 + x2,  l_AT = l_AT0 + x1 − x2,  strain ε = (x1 − x2)/l_AT0
initial state       x1(0) = x2(0) = 0 (Eqn 4.12)
</pre>
<p>With δref = 1 mm, <code>tendon.k1</code> in N/m equals 1000 × the thesis' k1 in N/mm for every α.
The tendon pulls but never pushes.</p>
<ul>
<li><b>drive = force</b> (thesis pipeline): F_AT from input <code>tendon.forceIn</code>;
b·dx2/dt = F_AT − F_CE − k2·x2 and x1 = x2 + δ(F_AT). Integrated exactly (exponential integrator) for held or ramped inputs.</li>
<li><b>drive = length</b> (coupling to a body model): x1 from input <code>mtu.lengthChange</code>;
b·dx2/dt = k1·δref·((x1 − x2)/δref)^α − F_CE − k2·x2. Exact for α = 1 while the tendon is taut,
otherwise adaptive Dormand–Prince 5(4) with error control (rtol 1e-12).</li>
<li><b>drive = joint</b> (coupling to a body model that knows joint angles): the length drive with
x1 from inputs <code>ankle.angle</code> and <code>knee.angle</code> (OpenSim gait2354's conventions:
dorsiflexion positive, 0 = neutral) through <code>mtu.geometry</code>; <code>momentArm</code>:
x1 = r·θ_ankle with r = <code>tendon.momentArm</code>, the knee ignored, so x1 = 0 at θ_ankle = 0
and the rest lengths are <code>tendon.restLength</code> and <code>muscle.restLength</code>;
<code>gait2354</code>: the path length l(θ_ankle, θ_knee) of OpenSim gait2354's <code>med_gas_r</code>
(a polynomial fitted to OpenSim's path, within 0.35 mm), r = ∂l/∂θ_ankle, x1 = l − l(0, 0): at rest
in the neutral pose. (The gait2354 model: Delp et al. 1990, Anderson and Pandy 1999, 2001, Thelen,
Seth, Anderson and Delp, opensim-org/opensim-models, CC BY 3.0.)
Outputs <code>mtu.length</code> = l_GM0 + l_AT0 + x1, <code>tendon.leverArm</code> = r and
<code>tendon.ankleMoment</code> = −r·F_AT (negative = plantarflexion).</li>
</ul>
<p>Results at a communication point do not depend on the communication step size. Inputs are held
over a step unless first derivatives are given with <code>fmi2SetRealInputDerivatives</code>
(canInterpolateInputs), then they are ramped. Tendon strain above 6–10 % is where tendons start to fail.</p>

<h2>Closed-form responses (α = 1, thesis §4)</h2>
<pre>
isometric (x1 ≡ 0), step F_CE = F0:  F_AT(t) = F0·k1/(k1+k2)·(1 − exp(−(k1+k2)·t/b))   (Eqn 4.22)
passive (F_CE ≡ 0), step F_AT = 1 N: x1(t) = (k1 + k2 − k1·exp(−k2·t/b))/(k1·k2)       (Eqn 4.29)
force-driven, constant inputs:       x2(t) = (F_AT − F_CE)·(1 − exp(−k2·t/b))/k2       (Eqn 5.2)
</pre>

<h2>Model Exchange</h2>
<p>In Model Exchange the outputs at an instant come from the inputs at that instant, so the
ankle moment of the inverse dynamics has no lag. The equations are those above, evaluated
where the solver asks. The tendon going slack or taut is the one non-smooth point; its event
indicator lets a solver locate it. The strain and contact warnings change no equation and are
checked in <code>fmi2CompletedIntegratorStep</code>. Between the instants a master sets a
continuous input, the FMU continues it linearly from the last values set (fmpy's CVode sets
inputs only in its root function); a value set in Event Mode starts it afresh.</p>
<table><tr><th></th><th></th></tr>
{ME_ROWS}</table>

<h2>Use from fmpy</h2>
<pre>
from fmpy import simulate_fmu
result = simulate_fmu('Achilles.fmu', stop_time=1.0, output_interval=1e-3,
                      start_values={'drive': 1, 'tendon.forceIn': 1000.0},
                      output=['tendon.force', 'mtu.displacement', 'tendon.strain'])
# tendon.strain ends at 3.1 %; with 'preset': 12 (a soft thesis fit) at 16.2 %, and the FMU warns
result = simulate_fmu('Achilles.fmu', fmi_type='ModelExchange', input=recording, ...)
</pre>
<p>Enumerations are set by their codes (below): <code>'drive': 3</code> is <code>inverseDynamics</code>.
From the command line: <code>fmpy simulate Achilles.fmu --start-values tendon.forceIn 1000 --show-plot</code>;
with a recording, <code>fmpy simulate Achilles.fmu --fmi-type ModelExchange --input-file input.csv</code>
(columns <code>time</code> and input names).</p>
"#;

/// The page's head, up to the opening `<body>`.
fn head(title: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>{title}</title>\n\
         <style>body{{font-family:sans-serif;max-width:70em;margin:auto;padding:1em}}\
         table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;vertical-align:top}}</style></head>\n\
         <body>\n"
    )
}

/// Achilles.fmu's page.
pub fn index_html() -> String {
    let table = &achilles::DESCRIPTION;
    let body = BODY.replace("{ME_ROWS}", &model_exchange_rows(table));
    format!(
        "{}{body}\n<h2>Variables</h2>\n<p>GUID <code>{}</code>. Parameters are SI; tools show the display unit named.</p>\n\
         <table><tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>\n{}</table>\n\
         <h2>Presets (parameter <code>preset</code>)</h2>\n<p>Fits of the thesis (Tables 5.3–5.6, linear tendon); with a preset the\n\
         values below replace <code>muscle.b</code>, <code>muscle.k2</code>, <code>tendon.k1</code> and <code>tendon.restLength</code>\n\
         (ultrasound rest length). Item 1 is <code>custom</code>.</p>\n\
         <table><tr><th>item</th><th>name</th><th>b [N.s/mm]</th><th>k2 [N/mm]</th><th>k1 [N/mm]</th><th>l_AT0 [mm]</th></tr>\n{}</table>\n\
         <h2>Enumerations</h2>\n<p>fmi2SetInteger (and fmpy's <code>start_values</code>) take the item's code.</p>\n\
         <table><tr><th>type</th><th>what</th><th>items (code name)</th></tr>\n{}</table>\n</body>\n</html>\n",
        head("Achilles.fmu"),
        achilles::GUID,
        html_rows(&variable_cells(table)),
        html_rows(&preset_cells()),
        html_rows(&enumeration_cells(table))
    )
}

/// The FMI 3.0 archive's page from the FMI 2.0 archive's `page` (same model, same
/// variables): each FMI 2.0 statement of [`FMI3_STATEMENTS`] on the page becomes its
/// FMI 3.0 counterpart, the functions both versions have take their `fmi3` names, and
/// the GUID `guid` becomes the 3.0 instantiation token. The result is checked, not the
/// input: a page that still names an FMI 2.0 function, the 44 functions, a GUID or
/// an FMI 2.0 FMU is an error quoting it, so that the 3.0 page never keeps a 2.0
/// statement by accident.
pub fn fmi3_page(page: &str, guid: &str, token: &str) -> Result<String, String> {
    let mut page = page.replace(
        &format!("GUID <code>{guid}</code>"),
        &format!("instantiationToken <code>{token}</code>"),
    );
    for (from, to) in FMI3_STATEMENTS {
        page = page.replace(from, to);
    }
    // The variables' descriptions (the table's, shared by both versions) and the
    // pages name functions and statuses that FMI 3.0 has under the same name.
    for (two, three) in FMI2_NAMES_IN_BOTH {
        page = page.replace(&format!("fmi2{two}"), &format!("fmi3{three}"));
    }
    for stale in ["fmi2", "44 functions", "GUID", "FMI 2.0 FMU", "FMI 2.0 has"] {
        if let Some(at) = page.find(stale) {
            let from = page[..at]
                .char_indices()
                .rev()
                .nth(60)
                .map_or(0, |(i, _)| i);
            let to = page[at..]
                .char_indices()
                .nth(60)
                .map_or(page.len(), |(i, _)| at + i);
            return Err(format!(
                "the FMI 3.0 page would still say {stale:?} (in {:?}): say in FMI3_STATEMENTS \
                 (fmu/src/documentation.rs) what the FMI 3.0 page says instead",
                &page[from..to]
            ));
        }
    }
    // The variable table's type column: FMI 3.0's Float64 and Int32.
    Ok(page
        .replace("<td>Real</td>", "<td>Float64</td>")
        .replace("<td>Integer</td>", "<td>Int32</td>"))
}

/// The FMI 2.0 pages' statements that read differently for FMI 3.0, each with its
/// FMI 3.0 counterpart.
const FMI3_STATEMENTS: [(&str, &str); 9] = [
    ("as an FMI 2.0 FMU", "as an FMI 3.0 FMU"),
    (
        "(one binary, all 44 functions)",
        "(one binary, the 75 functions of fmi3Functions.h)",
    ),
    (
        "Inputs are held\nover a step unless first derivatives are given with \
         <code>fmi2SetRealInputDerivatives</code>\n(canInterpolateInputs), then they are ramped.",
        "Inputs are held\nover a step: FMI 3.0 has no input derivatives (the FMI 2.0 \
         archive ramps an input whose derivative is set).",
    ),
    (
        "the torque is held over a\nstep, or ramped when its first derivative is set with \
         <code>fmi2SetRealInputDerivatives</code>\n(canInterpolateInputs).",
        "the torque is held over a\nstep (FMI 3.0 has no input derivatives; the FMI 2.0 archive \
         ramps a torque whose derivative is set).",
    ),
    (
        "records the inputs at t with the first\nderivatives set by \
         <code>fmi2SetRealInputDerivatives</code> (canInterpolateInputs; none set: the\ninput \
         held over the step).",
        "records the inputs at t, held over the\nstep (FMI 3.0 has no input derivatives; the \
         FMI 2.0 archive takes the ramp a master sets).",
    ),
    (
        "<p>fmi2SetInteger (and fmpy's",
        "<p>fmi3SetInt64 (FMI 3.0 sets an Enumeration as Int64; fmpy's",
    ),
    (
        "<code>start_values</code>) take the item's code.",
        "<code>start_values</code> too) takes the item's code.",
    ),
    ("FMI 2.0 has one declaration", "FMI 3.0 has one declaration"),
    ("fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates"),
];

/// The FMI 2.0 names (without `fmi2`) the pages and the tables' descriptions use,
/// with their FMI 3.0 names (the same meaning).
const FMI2_NAMES_IN_BOTH: [(&str, &str); 6] = [
    ("DoStep", "DoStep"),
    ("ExitInitializationMode", "ExitInitializationMode"),
    ("CompletedIntegratorStep", "CompletedIntegratorStep"),
    ("Warning", "Warning"),
    ("Error", "Error"),
    ("Discard", "Discard"),
];

const SEGMENT_BODY: &str = r#"<h1>AnkleSegment.fmu</h1>
<p>A rigid planar segment hinged at the ankle, as an FMI 2.0 FMU for Model Exchange and
Co-Simulation (one binary, all 44 functions), built on the same FMI layer as Achilles.fmu: the
whole body above the ankles in quiet standing (an inverted pendulum, the standard model of
standing balance; the default), or the foot hanging below the ankle
(<code>segment.comDistance</code> &lt; 0).</p>

<h2>Equations</h2>
<pre>
J·θ'' = m·g·d·sin θ − k·θ − c·θ' + τ
θ = ankle.angle (from the vertical through the ankle), θ' = ankle.omega, θ'' = ankle.alpha
m = segment.mass, d = segment.comDistance (signed: + above the ankle), J = segment.inertia (about the ankle, ≥ m·d²)
g = gravity, k = joint.stiffness, c = joint.damping, τ = ankle.torque (input, positive in the +θ sense)
</pre>
<p>Upright standing on a passive ankle needs k &gt; m·g·d (600 N.m/rad with the defaults); the
stiffness of the muscle–tendon unit that drives <code>ankle.torque</code> (e.g. Achilles.fmu's
k1·r²) counts toward it. Defaults: a 70 kg adult without the feet (68 kg), centre of mass 0.9 m
above the ankle, J = m·d² + m·(0.3 m)² = 61.2 kg.m2 (Winter's anthropometry).</p>
<p>Co-Simulation integrates the equation with an adaptive Dormand–Prince 5(4) method (relative
tolerance 1e-12), so results do not depend on the communication step; the torque is held over a
step, or ramped when its first derivative is set with <code>fmi2SetRealInputDerivatives</code>
(canInterpolateInputs). Model Exchange has the two states below; between the instants a master
sets the torque, the FMU continues it linearly from the last values set.</p>
<table><tr><th></th><th></th></tr>
{ME_ROWS}</table>

<h2>Use from fmpy</h2>
<pre>
from fmpy import simulate_fmu
result = simulate_fmu('AnkleSegment.fmu', stop_time=5.0, output_interval=1e-2,
                      start_values={'segment.comDistance': -0.07, 'segment.mass': 1.0,
                                    'segment.inertia': 0.012, 'ankle.angleStart': 0.5},
                      output=['ankle.angle', 'ankle.omega'])   # a hanging foot swinging
</pre>
"#;

/// AnkleSegment.fmu's page.
pub fn ankle_segment_html() -> String {
    let table = &ankle_segment::DESCRIPTION;
    let body = SEGMENT_BODY.replace("{ME_ROWS}", &model_exchange_rows(table));
    format!(
        "{}{body}\n<h2>Variables</h2>\n<p>GUID <code>{}</code>. Parameters are SI; tools show the display unit named.</p>\n\
         <table><tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>\n{}</table>\n\
         </body>\n</html>\n",
        head("AnkleSegment.fmu"),
        ankle_segment::GUID,
        html_rows(&variable_cells(table))
    )
}

const CONTROLLER_BODY: &str = r#"<h1>BalanceController.fmu</h1>
<p>A delayed proportional–derivative controller of a muscle's active force, as an FMI 2.0 FMU
for Co-Simulation and Model Exchange (one binary, all 44 functions), built on the same FMI layer
as Achilles.fmu and AnkleSegment.fmu: the delayed PD model of human standing balance
(Peterka 2002, J Neurophysiol 88:1097), meant to close the loop AnkleSegment.fmu
(<code>ankle.angle</code>, <code>ankle.omega</code>) → BalanceController.fmu (<code>angle</code>,
<code>omega</code> → <code>force</code>) → Achilles.fmu (<code>muscle.activeForce</code>).</p>

<h2>Law</h2>
<pre>
force(t) = clamp(force.bias + kp·(angle(t − delay) − angle.reference) + kd·omega(t − delay),
                 force.min, force.max)
</pre>
<p>Positive kp: a forward lean (positive angle) asks for more calf force. Before the start time
the inputs are taken constant at their values at the start (a constant pre-history), so at the
start the force is the law at the start inputs. <code>delay</code> = 0 is a pure PD controller
whose force follows its inputs directly.</p>

<h2>The delay line</h2>
<p>Co-Simulation: every <code>fmi2DoStep(t, h)</code> records the inputs at t with the first
derivatives set by <code>fmi2SetRealInputDerivatives</code> (canInterpolateInputs; none set: the
input held over the step). Between two communication points the past input is the ramp the
master announced, u(t_k) + u'(t_k)·(s − t_k): exact for what the master said, a held step
included, for any delay (no multiple of the step needed) and variable step sizes. The force after
the step is the law at t + h; with delay &lt; h the delayed time falls in the step just taken, on its
ramp. Only one delay of history is kept (reserved up front from delay/h: no allocation per step),
and it is part of the FMU state (get/set/serialize).</p>
<p>Model Exchange (no continuous states): the inputs are recorded at every
<code>fmi2CompletedIntegratorStep</code> and <code>fmi2NewDiscreteStates</code>, and the past is the
straight line between those points (and from the last one to the present input): as fine as the
integrator's steps. An input that jumps in Event Mode gives a time event (nextEventTime) one
delay later, where the force jumps.</p>
<p>ModelStructure declares that <code>force</code> depends on <code>angle</code> and <code>omega</code>:
FMI 2.0 has one declaration for every value of the parameters, and with delay = 0 (and at the start
time for any delay) it does.</p>

<h2>Use from fmpy</h2>
<pre>
import numpy as np
from fmpy import simulate_fmu
signal = np.array([(0.0, 0.01), (0.5, 0.01), (0.5, 0.03), (1.0, 0.03)],
                  dtype=[('time', float), ('angle', float)])   # a step of the lean at 0.5 s
result = simulate_fmu('BalanceController.fmu', fmi_type='CoSimulation', stop_time=1.0,
                      step_size=1e-3, input=signal, output=['force'])   # steps at 0.6 s
</pre>
"#;

/// BalanceController.fmu's page.
pub fn balance_controller_html() -> String {
    let table = &balance_controller::DESCRIPTION;
    format!(
        "{}{CONTROLLER_BODY}\n<h2>Variables</h2>\n<p>GUID <code>{}</code>. Parameters are SI; tools show the display unit named.</p>\n\
         <table><tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>\n{}</table>\n\
         </body>\n</html>\n",
        head("BalanceController.fmu"),
        balance_controller::GUID,
        html_rows(&variable_cells(table))
    )
}

/// The command that writes docs/variables.md, named on the page and by the test
/// that fails when the page is stale.
pub const VARIABLES_PAGE_COMMAND: &str =
    "cargo run --release -p fmu -- --variables-page docs/variables.md";

/// One FMU's section of docs/variables.md: its variables and enumerations, from
/// the rows of its `documentation/index.html`.
fn markdown_section(name: &str, table: &Description) -> String {
    let mut out = format!(
        "## {name}\n\nParameters are SI; tools show the display unit named.\n\n{}",
        markdown_table(&VARIABLE_HEADER, &variable_cells(table))
    );
    if !table.enumerations.is_empty() {
        out +=
            "\nEnumerations: fmi2SetInteger (and fmpy's `start_values`) take the item's code.\n\n";
        out += &markdown_table(&ENUMERATION_HEADER, &enumeration_cells(table));
    }
    out
}

/// docs/variables.md: the three FMUs' variable tables, as their
/// `documentation/index.html` shows them.
pub fn variables_markdown() -> String {
    format!(
        "# Variables\n\n\
         Every variable of the three FMUs, from their variable tables (`achilles/table/src/lib.rs`, \
         `segment/table/src/lib.rs`, `controller/table/src/lib.rs`), the rows each FMU's \
         `documentation/index.html` shows. Written by `{VARIABLES_PAGE_COMMAND}`; do not \
         edit it by hand: `cargo test -p fmu` fails when it differs from the tables. \
         [fmu.md](fmu.md) explains the variables and drives of Achilles.fmu, \
         [segment-and-controller.md](segment-and-controller.md) those of the other two.\n\n\
         {}\n\
         ### Presets (parameter `preset`)\n\n\
         Fits of the thesis (Tables 5.3–5.6, linear tendon); with a preset the values below \
         replace `muscle.b`, `muscle.k2`, `tendon.k1` and `tendon.restLength` (ultrasound rest \
         length). Item 1 is `custom`.\n\n{}\n{}\n{}",
        markdown_section("Achilles.fmu", &achilles::DESCRIPTION),
        markdown_table(&PRESET_HEADER, &preset_cells()),
        markdown_section("AnkleSegment.fmu", &ankle_segment::DESCRIPTION),
        markdown_section("BalanceController.fmu", &balance_controller::DESCRIPTION),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn docs_variables_md_is_what_the_tables_give() {
        let path = crate::workspace_root().join("docs").join("variables.md");
        let written = std::fs::read_to_string(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e}; write it with `{VARIABLES_PAGE_COMMAND}`",
                path.display()
            )
        });
        assert!(
            written == variables_markdown(),
            "{} differs from the variable tables: regenerate it with `{VARIABLES_PAGE_COMMAND}`",
            path.display()
        );
    }

    /// The 3.0 archive's page names no FMI 2.0 function, count or GUID, and is
    /// otherwise the 2.0 page (the same variables, presets, enumerations).
    #[test]
    fn the_fmi3_page_says_fmi3_where_the_fmi2_page_says_fmi2() {
        let two = index_html();
        let token = "{00000000-1111-5222-8333-444444444444}";
        let three = fmi3_page(&two, achilles::GUID, token).unwrap();
        for stale in [
            "fmi2",
            "FMI 2.0 FMU",
            "44 functions",
            "GUID",
            achilles::GUID,
        ] {
            assert!(!three.contains(stale), "the 3.0 page says {stale:?}");
        }
        for fresh in [
            "as an FMI 3.0 FMU",
            "the 75 functions of fmi3Functions.h",
            "fmi3CompletedIntegratorStep",
            "fmi3SetInt64",
            "FMI 3.0 has no input derivatives",
            &format!("instantiationToken <code>{token}</code>"),
        ] {
            assert!(three.contains(fresh), "the 3.0 page lacks {fresh:?}");
        }
        // the same rows, with FMI 3.0's type names
        assert_eq!(three.matches("<tr>").count(), two.matches("<tr>").count());
        let types = |page: &str, name: &str| page.matches(&format!("<td>{name}</td>")).count();
        assert_eq!(types(&three, "Float64"), types(&two, "Real"));
        assert_eq!(types(&three, "Int32"), types(&two, "Integer"));
        assert!(types(&two, "Real") > 40 && types(&three, "Real") == 0);
        // a 2.0 statement the 3.0 page has no counterpart for is refused, quoted
        let edited = two.replace("(one binary, all 44 functions)", "(all 44 functions)");
        let error = fmi3_page(&edited, achilles::GUID, token).unwrap_err();
        assert!(error.contains("(all 44 functions)"), "{error}");
        let edited = two.replace("<code>fmi2CompletedIntegratorStep</code>", "fmi2SetClock");
        let error = fmi3_page(&edited, achilles::GUID, token).unwrap_err();
        assert!(
            error.contains("\"fmi2\"") && error.contains("fmi2SetClock"),
            "{error}"
        );
    }

    /// The companion FMUs' 3.0 pages name no FMI 2.0 function, count or GUID either.
    #[test]
    fn the_companion_fmi3_pages_say_fmi3() {
        let token = "{00000000-1111-5222-8333-444444444444}";
        for (two, guid) in [
            (ankle_segment_html(), ankle_segment::GUID),
            (balance_controller_html(), balance_controller::GUID),
        ] {
            let three = fmi3_page(&two, guid, token).unwrap_or_else(|e| panic!("{e}"));
            assert!(three.contains("FMI 3.0 has no input derivatives"));
            assert!(three.contains("as an FMI 3.0 FMU") && !three.contains(guid));
            assert_eq!(three.matches("<tr>").count(), two.matches("<tr>").count());
        }
    }

    #[test]
    fn a_cell_is_escaped_for_each_format() {
        let rows = vec![vec!["`a<b`".to_string(), "x | y < 1".to_string()]];
        assert_eq!(
            html_rows(&rows),
            "<tr><td><code>a&lt;b</code></td><td>x | y &lt; 1</td></tr>\n"
        );
        assert_eq!(
            markdown_table(&["p", "q"], &rows),
            "| p | q |\n| --- | --- |\n| `a<b` | x \\| y &lt; 1 |\n"
        );
    }
}
