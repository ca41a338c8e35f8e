//! `documentation/index.html`: what the FMU does and the equations it implements (`INTRO`),
//! then, written by the packer `fmi2pack`, an optional note (the certified bounds of a design)
//! and the variable table with units and start values.

use crate::description::{DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, MODEL_IDENTIFIER, number};
use crate::model::Model;
use crate::vars::SCALARS;

/// The page's introduction (trusted HTML); `{id}`, `{stop}` and `{step}` are filled in by
/// [`index_html`].
const INTRO: &str = r#"<h1>{id}: leader-follower formation controller (FMI 2.0 co-simulation)</h1>
<p>One instance controls one follower robot (unicycle model (1)) from its measured position and
velocity relative to its leader. At every communication point it evaluates, on the FMU's own time
t (the start time plus the h of every completed <code>fmi2DoStep</code>):</p>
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
<p>The Integer output <code>limited</code> (<code>fmi2GetInteger</code>) says which limits were
active at this evaluation, as a bit set: <code>1</code> = u bounded (<code>||K e||_2 &gt; u_max</code>,
u scaled onto the circle), <code>2</code> = a clipped to a_max, <code>4</code> = omega clipped to
omega_max, <code>8</code> = v guard (<code>|v| &lt; v_min</code>, Remark 2); <code>0</code> = none.</p>
<p>Importer protocol: set the inputs measured at t, read <code>a</code> and <code>omega</code>,
apply them over [t, t + h], call <code>fmi2DoStep(t, h)</code>. Outputs are direct feedthrough of the
inputs. Exact partial derivatives are available through <code>fmi2GetDirectionalDerivative</code>.
The FMU state can be saved, restored and serialized. Default experiment: 0 to {stop} s, step {step} s.</p>
<p>The start values are read from <code>resources/start-values.txt</code> at instantiation (the same
numbers as in modelDescription.xml).</p>
"#;

/// The page for the start values `start`; `note_html` (trusted HTML, may be empty) goes into a
/// "Design" section.
pub fn index_html(start: &Model, note_html: &str) -> String {
    let intro = INTRO
        .replace("{id}", MODEL_IDENTIFIER)
        .replace("{stop}", &number(DEFAULT_STOP_TIME))
        .replace("{step}", &number(DEFAULT_STEP_SIZE));
    fmi2pack::documentation_html(MODEL_IDENTIFIER, &intro, note_html, &SCALARS, |vr| {
        crate::description::start_value(start, vr)
    })
}
