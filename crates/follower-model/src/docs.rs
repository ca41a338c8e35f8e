//! `documentation/index.html`: what the FMU does and the equations it implements (`INTRO`),
//! then, written by the packer `fmi_pack`, an optional note (the certified bounds of a design)
//! and the variable table with units and start values.

use crate::description::{DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, MODEL_IDENTIFIER, number};
use crate::fmi_version::FmiVersion;
use crate::model::Model;
use crate::vars::SCALARS;

/// The page's introduction (trusted HTML); `{id}`, `{stop}`, `{step}` and the version's names
/// (`{fmi}`, `{do_step}`, ...) are filled in by [`intro`].
const INTRO: &str = r#"<h1>{id}: leader-follower formation controller ({fmi} co-simulation)</h1>
<p>One instance controls one follower robot (unicycle model (1)) from its measured position and
velocity relative to its leader. At every communication point it evaluates, on the FMU's own time
t (the start time plus the h of every completed <code>{do_step}</code>):</p>
<ol>
<li>the desired offset <code>d(t) = d_f + (d_0 - d_f) exp(-lambda_d t)</code> (Assumption 1, Example 1);</li>
<li>the error of (2)-(4): <code>e = [rel_x - d_x(t), rel_y - d_y(t), rel_vx, rel_vy]</code>;</li>
<li>the Cartesian command of (9): <code>u = K e</code>, scaled onto the circle <code>||u||_2 = u_max</code>
when longer (a leader's u_max is the rho its followers were designed for);</li>
<li>the inversion of (6): <code>a = cos(theta) u1 + sin(theta) u2</code>,
<code>omega = (-sin(theta) u1 + cos(theta) u2) / v_eff</code> with
<code>v_eff = sign(v) max(|v|, v_min)</code>, <code>sign(0) = +1</code> (Remark 2; the first engagement
is logged in category <code>logEvents</code>);</li>
<li>the saturation <code>|a| &lt;= a_max</code>, <code>|omega| &lt;= omega_max</code>.</li>
</ol>
<p>The {integer} output <code>limited</code> (<code>{get_integer}</code>) says which limits were
active at this evaluation, as a bit set: <code>1</code> = u bounded (<code>||K e||_2 &gt; u_max</code>,
u scaled onto the circle), <code>2</code> = a clipped to a_max, <code>4</code> = omega clipped to
omega_max, <code>8</code> = v guard (<code>|v| &lt; v_min</code>, Remark 2); <code>0</code> = none.</p>
<h2>The envelope</h2>
<p>A certificate of the designer holds under conditions: the control period <code>h</code>, the
speed range <code>[speed_min, speed_max]</code>, no command limit engaged, a leader within rho and
noise inside its box. The FMU carries them as parameters and watches them at every
<code>{do_step}</code> (with the inputs of the step's start and the step's size). The Boolean output
<code>in_envelope</code> is true while every condition holds and entry happened (below); the {integer} output <code>envelope_flags</code>
has one bit per condition, set once it failed at any step since initialization:</p>
<table>
<tr><th>bit</th><th>condition failed</th></tr>
<tr><td>1</td><td>a communication step differed from h (relative 1e-9)</td></tr>
<tr><td>2</td><td>the speed v was outside [speed_min, speed_max]</td></tr>
<tr><td>4</td><td>u was bounded by u_max</td></tr>
<tr><td>8</td><td>a was clipped to a_max</td></tr>
<tr><td>16</td><td>omega was clipped to omega_max</td></tr>
<tr><td>32</td><td>the measured error left its set after entering it (noise beyond its box, a leader
beyond rho, a collision)</td></tr>
</table>
<p>The certificate covers the steady state: the speed, limit and error conditions are watched from
entry, the first instant at which the measured error is inside its set
<code>||e_p|| &lt;= e_p_bound + noise_p</code> and the desired offset has settled,
<code>||d(t) - d_f|| &lt;= 0.01 e_p_bound</code> (while d(t) moves, its rate d'(t) drives the error: a
transient, not a violation); the step size is watched from the first step. The first failure of each condition is logged once in category
<code>logEnvelope</code> with its time and values; FMU states, serialization and reset cover the
flags. A parameter at 0 switches its condition off: <code>h = 0</code> (the step is not watched),
<code>speed_max = 0</code> (no speed range; the largest double leaves the upper side open),
<code>e_p_bound = 0</code> (no bound: the error set is the plane, the offset is not waited for); the defaults are all 0 (no certificate). An FMU exported with a certificate has
DefaultExperiment stepSize = h.</p>
<p>Importer protocol: set the inputs measured at t, read <code>a</code> and <code>omega</code>,
apply them over [t, t + h], call <code>{do_step}(t, h)</code>. Outputs are direct feedthrough of the
inputs. Exact partial derivatives are available through {derivatives}.
The FMU state can be saved, restored and serialized. Default experiment: 0 to {stop} s, step {step} s.</p>
<p>The start values are read from <code>resources/start-values.txt</code> at instantiation (the same
numbers as in modelDescription.xml).</p>
"#;

/// The introduction with the names of FMI `version` (FMI 3.0 also describes the K array).
fn intro(version: FmiVersion) -> String {
    let (fmi, do_step, integer, get_integer, derivatives) = match version {
        FmiVersion::V2 => (
            "FMI 2.0",
            "fmi2DoStep",
            "Integer",
            "fmi2GetInteger",
            "<code>fmi2GetDirectionalDerivative</code>",
        ),
        FmiVersion::V3 => (
            "FMI 3.0",
            "fmi3DoStep",
            "Int32",
            "fmi3GetInt32",
            "<code>fmi3GetDirectionalDerivative</code> and <code>fmi3GetAdjointDerivative</code>",
        ),
    };
    let mut text = INTRO
        .replace("{id}", MODEL_IDENTIFIER)
        .replace("{stop}", &number(DEFAULT_STOP_TIME))
        .replace("{step}", &number(DEFAULT_STEP_SIZE))
        .replace("{fmi}", fmi)
        .replace("{do_step}", do_step)
        .replace("{integer}", integer)
        .replace("{get_integer}", get_integer)
        .replace("{derivatives}", derivatives);
    if version == FmiVersion::V3 {
        text.push_str(FMI3_NOTE);
    }
    text
}

/// What the FMI 3.0 page adds (trusted HTML).
const FMI3_NOTE: &str = r#"<p>FMI 3.0: the gain is one <code>Float64</code> array <code>K</code>
of dimensions 2 x 4, row-major (<code>fmi3SetFloat64</code> on its value reference takes the eight
values K[1,1], K[1,2], ..., K[2,4]); the independent variable is <code>time</code>. No event mode,
clocks, Model Exchange or Scheduled Execution: those functions return <code>fmi3Error</code>.</p>
"#;

/// The FMI 2.0 page for the start values `start`; `note_html` (trusted HTML, may be empty) goes
/// into a "Design" section.
pub fn index_html(start: &Model, note_html: &str) -> String {
    fmi_pack::documentation_html(
        MODEL_IDENTIFIER,
        &intro(FmiVersion::V2),
        note_html,
        &SCALARS,
        |vr| crate::description::start_value(start, vr),
    )
}

/// The FMI 3.0 page: the same text with FMI 3.0's names and the FMI 3.0 variables (the K array,
/// `time`). An `Err` says why the K array cannot be declared (never for this table).
pub fn index_html3(start: &Model, note_html: &str) -> Result<String, String> {
    fmi_pack::documentation_html3(
        MODEL_IDENTIFIER,
        &intro(FmiVersion::V3),
        note_html,
        &SCALARS,
        &crate::vars::ARRAYS,
        |vr| crate::description::start_value(start, vr),
    )
}
