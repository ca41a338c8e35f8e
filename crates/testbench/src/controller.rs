//! The follower controller seen from the testbench: one instance per robot.
//!
//! Two implementations of one [`Controller`] contract: [`FmiController`], the packed FMU loaded
//! with the `fmi` crate (what the testbench uses), and [`LawController`], the in-process
//! `formation_law` (for comparison; both must agree). The protocol is docs/fmu.md's: set the inputs
//! measured at t, read the outputs, apply them over [t, t + h], then `do_step(t, h)`; the
//! controller's time is its start time plus the sum of completed steps.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::FmiImport;
use formation_law::envelope::Envelope;
use formation_law::{Active, Inputs, Outputs, Params, names};
use formation_sim::error::{SimError, Source};
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// Which controller implementation drives the robots.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerKind {
    /// The packed FMU at this path, through the `fmi` crate (the default).
    Fmi(PathBuf),
    /// `formation_law` in process (for comparison).
    Law,
}

impl ControllerKind {
    /// `fmi` (the FMU at `fmu`, else [`follower_model::locate::default_fmu`]) or `law` (option
    /// `--controller`).
    pub fn from_name(name: &str, fmu: Option<&str>) -> Option<ControllerKind> {
        match name {
            "fmi" => Some(ControllerKind::Fmi(
                fmu.map(PathBuf::from)
                    .unwrap_or_else(follower_model::locate::default_fmu),
            )),
            "law" => Some(ControllerKind::Law),
            _ => None,
        }
    }

    /// Refuses an FMU controller whose file does not exist: what every simulating command
    /// checks before its pre-flight and its runs (not after them).
    pub fn check_exists(&self) -> Result<(), SimError> {
        match self {
            ControllerKind::Fmi(fmu) if !fmu.is_file() => Err(missing_fmu(fmu)),
            _ => Ok(()),
        }
    }

    /// `fmi` or `law`, as summaries and sweeps name the controller.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerKind::Fmi(_) => "fmi",
            ControllerKind::Law => "law",
        }
    }
}

/// The error of a controller FMU that is not there.
pub fn missing_fmu(fmu: &std::path::Path) -> SimError {
    SimError::fmu_message(
        fmu.display().to_string(),
        "no such file (build it with `make fmu`, or give --fmu PATH)",
    )
}

/// One controller instance.
pub trait Controller {
    /// Sets the measurements at the controller's current time and returns its outputs.
    fn evaluate(&mut self, inputs: &Inputs) -> Result<Outputs, SimError>;
    /// Completes the communication step [t, t + h].
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SimError>;
    /// The controller's own envelope outputs at the last evaluation (`in_envelope`,
    /// `envelope_flags`), when it watches an envelope (the FMU given one); None: it watches none.
    fn envelope(&self) -> Option<(bool, i32)> {
        None
    }
}

/// The testbench's reading of the law's [`Active`] flags (the flags themselves and their bit
/// layout are `formation_law`'s one definition).
pub trait Limits {
    /// A controller limit engaged: u bounded to u_max, a clipped to a_max or omega clipped to
    /// omega_max (the `limited` column; the v guard of Remark 2 is reported apart).
    fn any_limit(&self) -> bool;
}

impl Limits for Active {
    fn any_limit(&self) -> bool {
        self.u_bounded || self.a_saturated || self.omega_saturated
    }
}

/// The pure law in process.
pub struct LawController {
    params: Params,
    time: f64,
}

impl LawController {
    pub fn new(params: Params, start_time: f64) -> Self {
        LawController {
            params,
            time: start_time,
        }
    }
}

impl Controller for LawController {
    fn evaluate(&mut self, inputs: &Inputs) -> Result<Outputs, SimError> {
        // The law's own flags (`Outputs::active`), as the FMU reports them in `limited`.
        Ok(formation_law::evaluate(&self.params, self.time, inputs))
    }
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), SimError> {
        self.time += h;
        Ok(())
    }
}

/// The value reference of the variable `name` in an imported FMU's model description.
pub fn value_reference(import: &Fmi2Import, name: &str) -> Option<u32> {
    import
        .model_description()
        .model_variables
        .variables
        .iter()
        .find(|v| v.name == name)
        .map(|v| v.value_reference)
}

/// The packed FMU, imported once; instances share it.
pub struct FmuLibrary {
    import: Fmi2Import,
    path: String,
    inputs: [u32; 6],
    outputs: [u32; 8],
    /// Value reference of the Integer output `limited`.
    limited: u32,
}

impl FmuLibrary {
    /// Unpacks the FMU and resolves the contract's variables by name.
    pub fn load(path: &Path) -> Result<Rc<FmuLibrary>, SimError> {
        let p = path.display().to_string();
        if !path.is_file() {
            return Err(missing_fmu(path));
        }
        crate::fmu_log::install();
        let import: Fmi2Import =
            fmi::import::from_path(path).map_err(|e| SimError::fmu(&p, "cannot import: ", e))?;
        let mut lib = FmuLibrary {
            inputs: [0; 6],
            outputs: [0; 8],
            limited: 0,
            import,
            path: p.clone(),
        };
        for (i, name) in names::INPUTS.iter().enumerate() {
            lib.inputs[i] = lib.vr(name)?;
        }
        for (i, name) in names::REAL_OUTPUTS.iter().enumerate() {
            lib.outputs[i] = lib.vr(name)?;
        }
        lib.limited = lib.vr(names::LIMITED)?;
        Ok(Rc::new(lib))
    }

    /// The FMU at `path`, imported once per thread and shared by every later call on that thread
    /// with the same file (same path, size and modification time): a sweep unpacks the FMU once
    /// per worker, not once per run. The import (and its unpacked copy) lives until the thread
    /// ends, so only threads that end (a sweep's own pool) should use it.
    pub fn load_shared(path: &Path) -> Result<Rc<FmuLibrary>, SimError> {
        type Key = (PathBuf, u64, Option<std::time::SystemTime>);
        thread_local! {
            static CACHE: std::cell::RefCell<Vec<(Key, Rc<FmuLibrary>)>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        let key = |p: &Path| -> Option<Key> {
            let meta = std::fs::metadata(p).ok()?;
            Some((p.canonicalize().ok()?, meta.len(), meta.modified().ok()))
        };
        let Some(k) = key(path) else {
            return FmuLibrary::load(path); // reports the missing file
        };
        if let Some(lib) = CACHE.with(|c| {
            c.borrow()
                .iter()
                .find(|(ck, _)| *ck == k)
                .map(|(_, l)| l.clone())
        }) {
            return Ok(lib);
        }
        let lib = FmuLibrary::load(path)?;
        CACHE.with(|c| {
            let mut c = c.borrow_mut();
            c.retain(|(ck, _)| ck.0 != k.0); // a rewritten file replaces its stale import
            c.push((k, lib.clone()));
        });
        Ok(lib)
    }

    /// The value reference of a variable by name (never a magic number).
    pub fn vr(&self, name: &str) -> Result<u32, SimError> {
        value_reference(&self.import, name).ok_or_else(|| {
            SimError::fmu_message(
                &self.path,
                format!("modelDescription.xml has no variable `{name}`"),
            )
        })
    }

    pub fn path(&self) -> &str {
        &self.path
    }
}

/// The controller FMU's parameters for `params`, by their names in docs/fmu.md's table (`K[i,j]`,
/// the offset d(t), lambda_d and the limits): what [`FmiController`] sets before initialization
/// and what an SSP package binds to each controller component.
pub fn parameter_values(params: &Params) -> Vec<(String, f64)> {
    let k = params.k.iter().flatten().copied();
    let rest = [
        params.d0[0],
        params.df[0],
        params.d0[1],
        params.df[1],
        params.lambda_d,
        params.v_min,
        params.u_max,
        params.a_max,
        params.omega_max,
    ];
    // names::PARAMETERS is in this order: the gains row by row, then the fields of Params.
    names::PARAMETERS
        .iter()
        .zip(k.chain(rest))
        .map(|(n, v)| (n.to_string(), v))
        .collect()
}

/// The FMU's envelope parameters for `env`, by name ([`names::ENVELOPE_PARAMETERS`]' order).
pub fn envelope_values(env: &Envelope) -> [(&'static str, f64); 5] {
    let Envelope {
        h,
        speed_min,
        speed_max,
        e_p_bound,
        noise_p,
    } = *env;
    let values = [h, speed_min, speed_max, e_p_bound, noise_p];
    std::array::from_fn(|i| (names::ENVELOPE_PARAMETERS[i], values[i]))
}

/// One FMU instance (a robot's controller) driven through the `fmi` crate.
pub struct FmiController {
    lib: Rc<FmuLibrary>,
    instance: InstanceCS,
    inputs_buf: [f64; 6],
    /// The value references of `in_envelope` and `envelope_flags` when the instance was given
    /// an envelope, and their values at the last evaluation.
    envelope_vrs: Option<(u32, u32)>,
    envelope: Option<(bool, i32)>,
}

impl FmiController {
    /// Instantiates, sets the parameters (and the envelope's, when given) and initialises at
    /// `start_time`.
    pub fn new(
        lib: Rc<FmuLibrary>,
        instance_name: &str,
        params: Params,
        envelope: Option<Envelope>,
        start_time: f64,
    ) -> Result<Self, SimError> {
        // The FMU's log messages from here on are this instance's.
        crate::fmu_log::clear();
        let fail = |what: &str, e: Source| {
            SimError::fmu(
                &lib.path,
                format!("{what} of instance `{instance_name}`: "),
                crate::fmu_log::Logged::new(e),
            )
        };
        let mut instance = lib
            .import
            .instantiate_cs(instance_name, false, false)
            .map_err(|e| fail("fmi2Instantiate", e.into()))?;
        instance
            .setup_experiment(None, start_time, None)
            .map_err(|e| fail("fmi2SetupExperiment", e.into()))?;
        let mut parameters = parameter_values(&params);
        if let Some(env) = &envelope {
            parameters.extend(envelope_values(env).map(|(n, v)| (n.to_string(), v)));
        }
        let (names, values): (Vec<String>, Vec<f64>) = parameters.into_iter().unzip();
        let vrs = names
            .iter()
            .map(|n| lib.vr(n))
            .collect::<Result<Vec<_>, _>>()?;
        instance
            .set_real(&vrs, &values)
            .map_err(|e| fail("fmi2SetReal (parameters)", e.into()))?;
        instance
            .enter_initialization_mode()
            .map_err(|e| fail("fmi2EnterInitializationMode", e.into()))?;
        instance
            .exit_initialization_mode()
            .map_err(|e| fail("fmi2ExitInitializationMode", e.into()))?;
        let envelope_vrs = match envelope {
            Some(_) => Some((lib.vr(names::IN_ENVELOPE)?, lib.vr(names::ENVELOPE_FLAGS)?)),
            None => None,
        };
        Ok(FmiController {
            lib,
            instance,
            inputs_buf: [0.0; 6],
            envelope_vrs,
            envelope: None,
        })
    }

    fn fail(&self, what: &str, e: impl Into<Source>) -> SimError {
        SimError::fmu(
            &self.lib.path,
            format!("{what}: "),
            crate::fmu_log::Logged::new(e),
        )
    }
}

impl Controller for FmiController {
    fn evaluate(&mut self, x: &Inputs) -> Result<Outputs, SimError> {
        self.inputs_buf = [x.rel_x, x.rel_y, x.rel_vx, x.rel_vy, x.theta, x.v];
        self.instance
            .set_real(&self.lib.inputs, &self.inputs_buf)
            .map_err(|e| self.fail("fmi2SetReal (inputs)", e))?;
        let mut out = [0.0; 8];
        self.instance
            .get_real(&self.lib.outputs, &mut out)
            .map_err(|e| self.fail("fmi2GetReal (outputs)", e))?;
        let mut limited = [0];
        self.instance
            .get_integer(&[self.lib.limited], &mut limited)
            .map_err(|e| self.fail("fmi2GetInteger (limited)", e))?;
        if let Some((in_envelope, flags)) = self.envelope_vrs {
            let (mut b, mut f) = ([0], [0]);
            self.instance
                .get_boolean(&[in_envelope], &mut b)
                .map_err(|e| self.fail("fmi2GetBoolean (in_envelope)", e))?;
            self.instance
                .get_integer(&[flags], &mut f)
                .map_err(|e| self.fail("fmi2GetInteger (envelope_flags)", e))?;
            self.envelope = Some((b[0] != 0, f[0]));
        }
        Ok(Outputs {
            a: out[0],
            omega: out[1],
            e: [out[2], out[3], out[4], out[5]],
            u: [out[6], out[7]],
            active: Active::from_bits(limited[0]),
        })
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SimError> {
        self.instance
            .do_step(t, h, true)
            .map_err(|e| self.fail(&format!("fmi2DoStep(t = {t}, h = {h})"), e))?;
        Ok(())
    }

    fn envelope(&self) -> Option<(bool, i32)> {
        self.envelope
    }
}

impl Drop for FmiController {
    fn drop(&mut self) {
        // fmi2Terminate before the instance's own Drop calls fmi2FreeInstance.
        let _ = self.instance.terminate();
    }
}
