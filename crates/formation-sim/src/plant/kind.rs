//! Which plant integrates the robots: one enum for the scenario key `plant`, the option
//! `--plant`, the summaries' `plant` and the world FMU's Integer parameter `plant`.

use serde::{Deserialize, Serialize};

/// Which plant integrates the robots (serialised as its name: `"rapier"`, `"unicycle"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// rapier2d differential-drive rigid bodies (the default).
    Rapier,
    /// Model (1) integrated with RK4, commands held over each control period.
    Unicycle,
}

/// A plant name that is none of [`PlantKind::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown plant `{0}`: must be rapier or unicycle")]
pub struct UnknownPlant(pub String);

impl PlantKind {
    /// Every plant, in the order `--help` lists them.
    pub const ALL: [PlantKind; 2] = [PlantKind::Rapier, PlantKind::Unicycle];

    /// The plant's name: the scenario key's and the option's value.
    pub fn as_str(self) -> &'static str {
        match self {
            PlantKind::Rapier => "rapier",
            PlantKind::Unicycle => "unicycle",
        }
    }

    /// One line on what the plant is (the option's `--help`).
    pub fn description(self) -> &'static str {
        match self {
            PlantKind::Rapier => "rapier2d differential-drive rigid bodies",
            PlantKind::Unicycle => "model (1), the exact unicycle (RK4)",
        }
    }

    /// The plant's code in the world FMU's Integer parameter `plant` (docs/world-fmu.md):
    /// 0 the unicycle, 1 rapier.
    pub fn code(self) -> i32 {
        match self {
            PlantKind::Unicycle => 0,
            PlantKind::Rapier => 1,
        }
    }

    /// The plant of the world FMU's code `code`, if it is one ([`PlantKind::code`]).
    pub fn from_code(code: i32) -> Option<PlantKind> {
        PlantKind::ALL.into_iter().find(|p| p.code() == code)
    }
}

impl std::str::FromStr for PlantKind {
    type Err = UnknownPlant;

    /// The plant named `rapier` or `unicycle`.
    fn from_str(name: &str) -> Result<PlantKind, UnknownPlant> {
        PlantKind::ALL
            .into_iter()
            .find(|p| p.as_str() == name)
            .ok_or_else(|| UnknownPlant(name.to_string()))
    }
}

impl std::fmt::Display for PlantKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Name, serde and code round-trip for every plant; other names and codes are refused.
    #[test]
    fn names_and_codes_round_trip() {
        for p in PlantKind::ALL {
            assert_eq!(p.as_str().parse::<PlantKind>(), Ok(p));
            assert_eq!(p.to_string(), p.as_str());
            assert_eq!(serde_json::to_string(&p).unwrap(), format!("\"{p}\""));
            assert_eq!(PlantKind::from_code(p.code()), Some(p));
        }
        assert_eq!(
            "Rapier".parse::<PlantKind>().unwrap_err().to_string(),
            "unknown plant `Rapier`: must be rapier or unicycle"
        );
        assert_eq!(PlantKind::from_code(2), None);
        assert_eq!(
            (PlantKind::Unicycle.code(), PlantKind::Rapier.code()),
            (0, 1)
        );
    }
}
