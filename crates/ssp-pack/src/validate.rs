//! What a [`System`] must satisfy before it is written: the SSP schema's rules that libcosim
//! enforces, and the cases where fmpy's `simulate_ssp` would silently run something else
//! (docs/cosim-research.md, sections 3 and 4).

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use crate::model::{Component, Connection, Kind, System, Value, VarType};

/// Why a system was refused or a package could not be written; names the element.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    #[error("system `{system}`: {what} has an empty name")]
    EmptyName { system: String, what: String },
    #[error(
        "component `{name}`: a component name must not contain `/`, `\\` or `.` (it names the file resources/NAME.ssv and, in fmpy and fmucontainer, the prefix NAME.)"
    )]
    BadComponentName { name: String },
    #[error("component `{name}` is declared twice")]
    DuplicateComponent { name: String },
    #[error(
        "component `{short}` is a prefix of component `{long}`: fmpy's simulate_ssp applies parameters to every component whose name startswith(`{short}`), so `{long}`'s values would go to both (name them e.g. ctrl_01, ctrl_10)"
    )]
    PrefixName { short: String, long: String },
    #[error("component `{element}`: connector `{connector}` is declared twice")]
    DuplicateConnector { element: String, connector: String },
    #[error("component `{element}`: parameter `{name}` is set twice in its parameter set")]
    DuplicateParameter { element: String, name: String },
    #[error("component `{element}`: parameter `{name}` = {value} is not a finite number")]
    NonFiniteParameter {
        element: String,
        name: String,
        value: f64,
    },
    #[error("connection {start} -> {end}: no component named `{element}`")]
    UnknownElement {
        start: String,
        end: String,
        element: String,
    },
    #[error(
        "connection {start} -> {end}: component `{element}` declares no connector `{connector}` (libcosim: \"No connector named\")"
    )]
    UnknownConnector {
        start: String,
        end: String,
        element: String,
        connector: String,
    },
    #[error(
        "connection {start} -> {end}: `{endpoint}` is a connector of kind {found}, but a connection's {side} must be an {expected}"
    )]
    WrongKind {
        start: String,
        end: String,
        endpoint: String,
        side: &'static str,
        expected: &'static str,
        found: &'static str,
    },
    #[error("connection {start} -> {end}: connects a {start_type} to a {end_type}")]
    TypeMismatch {
        start: String,
        end: String,
        start_type: &'static str,
        end_type: &'static str,
    },
    #[error("input `{endpoint}` is the end of {count} connections; an input takes exactly one")]
    InputConnectedTwice { endpoint: String, count: usize },
    #[error(
        "input connector `{endpoint}` is not connected: fmpy's simulate_ssp would feed it the source of another connection; declare only connected inputs"
    )]
    UnconnectedInput { endpoint: String },
    #[error(
        "system `{system}`: default experiment start {start}, stop {stop}, step {step}: need finite start < stop and 0 < step <= stop - start"
    )]
    BadExperiment {
        system: String,
        start: f64,
        stop: f64,
        step: f64,
    },
    #[error("component `{element}`: no FMU file given for its source `{fmu_source}`")]
    MissingFmu { element: String, fmu_source: String },
    #[error(
        "component `{element}`: source `{fmu_source}` must be a relative path inside the package (no `..`, not absolute, not a .ssv)"
    )]
    BadSource { element: String, fmu_source: String },
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Archive(#[from] fmi_pack::ArchiveError),
    #[error("container description: {0}")]
    Container(String),
}

impl System {
    /// Checks the system: unique, non-prefix component names; declared, unique connectors; finite
    /// parameter values; every connection from a declared output to a declared input of the same
    /// type; every input connected exactly once; a valid experiment.
    pub fn validate(&self) -> Result<(), SspError> {
        if self.name.is_empty() {
            return Err(SspError::EmptyName {
                system: self.name.clone(),
                what: "the system".into(),
            });
        }
        self.check_experiment()?;
        let mut names = BTreeSet::new();
        for c in &self.components {
            self.check_component(c)?;
            if !names.insert(c.name.as_str()) {
                return Err(SspError::DuplicateComponent {
                    name: c.name.clone(),
                });
            }
        }
        check_prefixes(&names)?;
        let mut ends: BTreeMap<(String, String), usize> = BTreeMap::new();
        for conn in &self.connections {
            self.check_connection(conn)?;
            *ends
                .entry((conn.end.element.clone(), conn.end.connector.clone()))
                .or_default() += 1;
        }
        self.check_inputs_connected(&ends)
    }

    /// Finite start < stop and 0 < step <= stop - start.
    fn check_experiment(&self) -> Result<(), SspError> {
        let e = self.experiment;
        if !(e.start.is_finite()
            && e.stop.is_finite()
            && e.base_step.is_finite()
            && e.start < e.stop
            && e.base_step > 0.0
            && e.base_step <= e.stop - e.start)
        {
            return Err(SspError::BadExperiment {
                system: self.name.clone(),
                start: e.start,
                stop: e.stop,
                step: e.base_step,
            });
        }
        Ok(())
    }

    /// One component: its name, source, connectors and parameter values.
    fn check_component(&self, c: &Component) -> Result<(), SspError> {
        if c.name.is_empty() {
            return Err(SspError::EmptyName {
                system: self.name.clone(),
                what: "a component".into(),
            });
        }
        if c.name.contains(['/', '\\', '.']) {
            return Err(SspError::BadComponentName {
                name: c.name.clone(),
            });
        }
        let src = std::path::Path::new(&c.source);
        if c.source.is_empty()
            || src.is_absolute()
            || c.source.starts_with('/')
            || c.source.ends_with(".ssv")
            || src
                .components()
                .any(|p| matches!(p, std::path::Component::ParentDir))
        {
            return Err(SspError::BadSource {
                element: c.name.clone(),
                fmu_source: c.source.clone(),
            });
        }
        let mut conns = BTreeSet::new();
        for k in &c.connectors {
            if k.name.is_empty() {
                return Err(SspError::EmptyName {
                    system: self.name.clone(),
                    what: format!("a connector of component `{}`", c.name),
                });
            }
            if !conns.insert(k.name.as_str()) {
                return Err(SspError::DuplicateConnector {
                    element: c.name.clone(),
                    connector: k.name.clone(),
                });
            }
        }
        if let Some(ps) = &c.parameters {
            let mut seen = BTreeSet::new();
            for p in &ps.parameters {
                if p.name.is_empty() {
                    return Err(SspError::EmptyName {
                        system: self.name.clone(),
                        what: format!("a parameter of component `{}`", c.name),
                    });
                }
                if !seen.insert(p.name.as_str()) {
                    return Err(SspError::DuplicateParameter {
                        element: c.name.clone(),
                        name: p.name.clone(),
                    });
                }
                if let Value::Real(v) = p.value
                    && !v.is_finite()
                {
                    return Err(SspError::NonFiniteParameter {
                        element: c.name.clone(),
                        name: p.name.clone(),
                        value: v,
                    });
                }
            }
        }
        Ok(())
    }

    /// One connection: both ends declared connectors, from an output to an input of one type.
    fn check_connection(&self, conn: &Connection) -> Result<(), SspError> {
        let (s, t) = (conn.start.to_string(), conn.end.to_string());
        let mut types = [VarType::Real; 2];
        for (i, (ep, side, want)) in [
            (&conn.start, "start", Kind::Output),
            (&conn.end, "end", Kind::Input),
        ]
        .into_iter()
        .enumerate()
        {
            let comp = self
                .component(&ep.element)
                .ok_or_else(|| SspError::UnknownElement {
                    start: s.clone(),
                    end: t.clone(),
                    element: ep.element.clone(),
                })?;
            let k = comp
                .connectors
                .iter()
                .find(|k| k.name == ep.connector)
                .ok_or_else(|| SspError::UnknownConnector {
                    start: s.clone(),
                    end: t.clone(),
                    element: ep.element.clone(),
                    connector: ep.connector.clone(),
                })?;
            if k.kind != want {
                return Err(SspError::WrongKind {
                    start: s.clone(),
                    end: t.clone(),
                    endpoint: ep.to_string(),
                    side,
                    expected: want.as_str(),
                    found: k.kind.as_str(),
                });
            }
            types[i] = k.ty;
        }
        if types[0] != types[1] {
            return Err(SspError::TypeMismatch {
                start: s,
                end: t,
                start_type: types[0].tag(),
                end_type: types[1].tag(),
            });
        }
        Ok(())
    }

    /// Every input connector is the end of exactly one connection (`ends` counts them).
    fn check_inputs_connected(
        &self,
        ends: &BTreeMap<(String, String), usize>,
    ) -> Result<(), SspError> {
        for c in &self.components {
            for k in c.connectors.iter().filter(|k| k.kind == Kind::Input) {
                let endpoint = format!("{}.{}", c.name, k.name);
                match ends.get(&(c.name.clone(), k.name.clone())) {
                    None => return Err(SspError::UnconnectedInput { endpoint }),
                    Some(&count) if count > 1 => {
                        return Err(SspError::InputConnectedTwice { endpoint, count });
                    }
                    Some(_) => {}
                }
            }
        }
        Ok(())
    }
}

/// No component name is a prefix of another (fmpy matches parameters with `startswith`).
fn check_prefixes(names: &BTreeSet<&str>) -> Result<(), SspError> {
    // Sorted, a name's extensions follow it directly, so checking neighbours finds every
    // prefix pair ("a" < "a0" < "ab" < "b").
    let sorted: Vec<&str> = names.iter().copied().collect();
    for w in sorted.windows(2) {
        if w[1].starts_with(w[0]) {
            return Err(SspError::PrefixName {
                short: w[0].to_string(),
                long: w[1].to_string(),
            });
        }
    }
    Ok(())
}
