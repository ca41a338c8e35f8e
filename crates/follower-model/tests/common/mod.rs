//! Shared by the integration tests: the packed FMU (built from this build's cdylib) and small
//! helpers around the `fmi` crate.
#![allow(dead_code)]

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{Common, InstanceCS};
use fmi::traits::FmiInstance;
use follower_model::law::{Inputs, Params};
use follower_model::vars::{INPUTS, Vr};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The follower's cdylib (the crate `formation-follower`, `crates/formation-follower`): `$FMU_CDYLIB` if set,
/// else `libformation_follower.so` in the profile directory of this test executable
/// (`target/<profile>/`, the parent of its `deps/`), where `cargo build -p formation-follower` of
/// the same profile writes it. `cargo test -p follower-model` does not build another package's cdylib:
/// `make fmu` (or that `cargo build`) does.
pub fn cdylib() -> PathBuf {
    const BUILD: &str = "build it with `make fmu` or `cargo build --release -p formation-follower`";
    if let Some(path) = std::env::var_os("FMU_CDYLIB") {
        let path = PathBuf::from(path);
        assert!(
            path.is_file(),
            "FMU_CDYLIB = {} is not a file: {BUILD}",
            path.display()
        );
        return path;
    }
    let exe = std::env::current_exe().expect("test executable path");
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("the test executable lies in target/<profile>/deps/");
    let path = profile_dir.join("libformation_follower.so");
    assert!(
        path.is_file(),
        "{} is missing: {BUILD} (same profile), or point FMU_CDYLIB at it",
        path.display()
    );
    path
}

/// The FMU packed once per test binary into a folder of its own whose name has a space (the
/// `fmi` crate unzips it again into a directory of its own; tests/fmu/test_misuse.py covers
/// resource paths with spaces): `target/tmp/<test binary>/fmu test/`, emptied first, so runs do
/// not pile up copies (a static's temporary folder is never dropped, so never removed).
pub fn packed_fmu() -> &'static Path {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(env!("CARGO_CRATE_NAME"))
            .join("fmu test");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("the packed FMU's folder");
        let path = dir.join("FormationFollower.fmu");
        follower_model::pack::pack(&cdylib(), &path).expect("pack");
        path
    })
}

pub fn import(path: &Path) -> Fmi2Import {
    fmi::import::from_path::<Fmi2Import>(path).expect("import FMU")
}

/// An initialized instance with parameters `p` at start time `t0`.
pub fn start(imp: &Fmi2Import, name: &str, p: &Params, t0: f64) -> InstanceCS {
    let mut inst = imp.instantiate_cs(name, false, false).expect("instantiate");
    set_params(&mut inst, p);
    FmiInstance::enter_initialization_mode(&mut inst, None, t0, None).expect("enter init");
    FmiInstance::exit_initialization_mode(&mut inst).expect("exit init");
    inst
}

pub const K_VRS: [Vr; 8] = follower_model::vars::K_FLAT;

pub fn raw(vrs: &[Vr]) -> Vec<u32> {
    vrs.iter().map(|v| v.raw()).collect()
}

pub fn set_params(inst: &mut InstanceCS, p: &Params) {
    let mut vrs = raw(&K_VRS);
    let mut vals: Vec<f64> = p.k.iter().flatten().copied().collect();
    for (vr, x) in [
        (Vr::DX0, p.d0[0]),
        (Vr::DXF, p.df[0]),
        (Vr::DY0, p.d0[1]),
        (Vr::DYF, p.df[1]),
        (Vr::LambdaD, p.lambda_d),
        (Vr::VMin, p.v_min),
        (Vr::UMax, p.u_max),
        (Vr::AMax, p.a_max),
        (Vr::OmegaMax, p.omega_max),
    ] {
        vrs.push(vr.raw());
        vals.push(x);
    }
    inst.set_real(&vrs, &vals).expect("set parameters");
}

pub fn set_inputs(inst: &mut InstanceCS, x: &Inputs) {
    let vals = [x.rel_x, x.rel_y, x.rel_vx, x.rel_vy, x.theta, x.v];
    inst.set_real(&raw(&INPUTS), &vals).expect("set inputs");
}

/// The eight Real outputs in the order of `follower_model::vars::REAL_OUTPUTS`.
pub fn get_outputs(inst: &mut InstanceCS) -> [f64; 8] {
    let mut out = [0.0; 8];
    inst.get_real(&raw(&follower_model::vars::REAL_OUTPUTS), &mut out)
        .expect("get outputs");
    out
}

/// The Integer output `limited` (the bit set of `follower_model::law::Active::bits`).
pub fn get_limited(inst: &mut InstanceCS) -> i32 {
    let mut out = [0];
    inst.get_integer(&raw(&[Vr::Limited]), &mut out)
        .expect("get limited");
    out[0]
}

/// A small deterministic generator (xorshift64*) for randomised tests without a dependency.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

pub fn law_outputs(p: &Params, t: f64, x: &Inputs) -> [f64; 8] {
    let y = follower_model::law::evaluate(p, t, x);
    [y.a, y.omega, y.e[0], y.e[1], y.e[2], y.e[3], y.u[0], y.u[1]]
}

/// A deterministic input sequence that visits every branch of the law for [`limited_params`]:
/// plain points, |v| < v_min (also v = 0 and negative v), ||K e|| > u_max, |a| > a_max and
/// |omega| > omega_max.
pub fn input_sequence(n: usize) -> Vec<Inputs> {
    (0..n)
        .map(|i| {
            let s = i as f64;
            let v = match i % 7 {
                0 => 0.0,
                1 => -0.003,
                2 => 0.2 + 0.01 * s,
                3 => -0.5,
                _ => 0.05 * (0.3 * s).sin(),
            };
            Inputs {
                rel_x: 1.0 + 0.3 * (0.7 * s).sin() * if i % 5 == 0 { 10.0 } else { 1.0 },
                rel_y: 0.45 + 0.2 * (1.3 * s).cos(),
                rel_vx: 0.05 * (0.9 * s).sin(),
                rel_vy: -0.04 * (0.4 * s).cos(),
                theta: -3.0 + 0.37 * s,
                v,
            }
        })
        .collect()
}

/// Limits that engage on some points of [`input_sequence`].
pub fn limited_params() -> Params {
    Params {
        k: [
            [-19.7203, 0.3, -47.1743, -0.2],
            [0.1, -19.7203, 0.4, -47.1743],
        ],
        u_max: 5.0,
        a_max: 2.0,
        omega_max: 40.0,
        ..Params::default()
    }
}
