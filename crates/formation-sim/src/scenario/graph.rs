//! The leader graph: every robot's leader by name, no cycle, some robot tracking the reference.

use super::Checker;
use super::raw::RawScenario;
use crate::error::SimError;

/// Each robot's leader by index: names non-empty and unique, every `leader` names another robot,
/// and every chain ends at a robot that tracks the reference (no cycles).
pub(super) fn leader_indices(
    c: &Checker,
    raw: &RawScenario,
) -> Result<Vec<Option<usize>>, SimError> {
    if raw.robots.is_empty() {
        return Err(c.err("robots", "[]", "needs at least one robot"));
    }
    let names: Vec<&str> = raw.robots.iter().map(|r| r.name.as_str()).collect();
    for (i, n) in names.iter().enumerate() {
        // A name becomes part of file names, CSV headers and FMI variable names.
        if let Some(why) = output_guard::name_problem(n) {
            return Err(c.err(
                &format!("robots[{i}].name"),
                format!("{n:?}"),
                &format!("cannot be a name: {why}"),
            ));
        }
        if names[..i].contains(n) {
            return Err(c.err(
                &format!("robots[{i}].name"),
                format!("\"{n}\""),
                "is used by an earlier robot",
            ));
        }
    }
    let mut leaders = Vec::with_capacity(names.len());
    for (i, r) in raw.robots.iter().enumerate() {
        let leader = match &r.leader {
            None => None,
            Some(l) => match names.iter().position(|n| n == l) {
                Some(j) if j == i => {
                    return Err(c.err(
                        &format!("robots[{i}].leader"),
                        format!("\"{l}\""),
                        "a robot cannot follow itself",
                    ));
                }
                Some(j) => Some(j),
                None => {
                    return Err(c.err(
                        &format!("robots[{i}].leader"),
                        format!("\"{l}\""),
                        &format!("no robot has that name (robots: {})", names.join(", ")),
                    ));
                }
            },
        };
        leaders.push(leader);
    }
    for i in 0..leaders.len() {
        let (mut j, mut hops) = (i, 0);
        while let Some(l) = leaders[j] {
            j = l;
            hops += 1;
            if hops > leaders.len() {
                return Err(c.err(
                    &format!("robots[{i}].leader"),
                    format!("\"{}\"", raw.robots[i].leader.as_deref().unwrap_or("")),
                    "the leader chain is a cycle: some robot must track the reference",
                ));
            }
        }
    }
    Ok(leaders)
}
