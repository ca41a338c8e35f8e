//! The replay section of `report.html`: the run's decimated series as one JSON object embedded
//! in the page, and the canvas viewer (`replay.js`, vanilla JS, no library, no network) that
//! draws it. Everything the viewer shows comes from the run's [`SeriesPoint`]s and the summary;
//! nothing is read back from trajectory.csv.

use crate::observers::SeriesPoint;
use crate::run::RunOutput;
use formation_sim::scenario::Scenario;
use serde::Serialize;

/// The viewer, included as is (no build step).
const SCRIPT: &str = include_str!("replay.js");

/// At most this many frames, evenly spaced over the run.
pub const MAX_FRAMES: usize = 300;
/// At most this many (robot, frame) samples: a 1000-robot run gets 100 frames, so its page
/// stays a few megabytes and opens in about a second.
pub const SAMPLE_BUDGET: usize = 100_000;
/// At least this many frames, whatever the budget says.
pub const MIN_FRAMES: usize = 30;

/// One follower's certificate as the replay draws it: the tube and the plot's bound lines.
#[derive(Serialize)]
struct Follower {
    /// Index of the robot in `names`.
    robot: usize,
    bound: Option<f64>,
    sampled_bound: Option<f64>,
    /// The steady window [from, to] (s), if the run had one.
    window: Option<[f64; 2]>,
}

/// A contact (from summary.json's `collisions`) or the closest approach (`min_distance_at`):
/// the run records when and which pair, not where; the viewer marks the pair's midpoint.
#[derive(Serialize)]
struct Event {
    t: f64,
    pair: [usize; 2],
    /// The impulse (N s) of a contact, the distance (m) of the closest approach.
    value: f64,
}

/// Everything the viewer draws. Per-frame fields are flat arrays indexed `frame * n + robot`.
#[derive(Serialize)]
struct Data<'a> {
    names: Vec<&'a str>,
    /// Index of each robot's leader, -1 for a robot that tracks the reference.
    leader: Vec<i64>,
    length: Vec<f64>,
    width: Vec<f64>,
    followers: Vec<Follower>,
    /// The time of each frame (s).
    t: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    theta: Vec<f64>,
    /// The true position error e_p (the desired position is (x, y) - e_p).
    ex: Vec<f64>,
    ey: Vec<f64>,
    a: Vec<f64>,
    omega: Vec<f64>,
    limited: Vec<i32>,
    /// The reference's path, decimated like the frames.
    reference: Vec<[f64; 2]>,
    collisions: Vec<Event>,
    closest: Option<Event>,
    /// The distance below which the plant measures pairs (m): no `closest`, none came closer.
    proximity: f64,
    /// The run's control period (s): the frames' times are multiples of it.
    control_period: f64,
}

/// Rounded to `digits` decimals: positions to 0.1 mm keep the page small (and the division by
/// the power of ten keeps the shortest decimal form short).
fn round_to(v: f64, digits: i32) -> f64 {
    let p = 10f64.powi(digits);
    if v.is_finite() {
        (v * p).round() / p
    } else {
        v
    }
}

/// Three significant digits (the errors and commands span decades).
fn sig3(v: f64) -> f64 {
    if v.is_finite() {
        format!("{v:.2e}").parse().unwrap_or(v)
    } else {
        v
    }
}

/// Which of a series' `len` samples become frames: at most [`MAX_FRAMES`] and
/// [`SAMPLE_BUDGET`] / `robots`, evenly spaced, the first and the last included.
pub fn frame_indices(len: usize, robots: usize) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    let budget = (SAMPLE_BUDGET / robots.max(1)).max(MIN_FRAMES);
    let frames = len.min(MAX_FRAMES).min(budget).max(1);
    if frames == 1 {
        return vec![0];
    }
    (0..frames)
        .map(|j| (j * (len - 1) + (frames - 1) / 2) / (frames - 1))
        .collect()
}

/// The replay's data as JSON, safe inside a `<script>` element (every `<` escaped).
fn data_json(sc: &Scenario, run: &RunOutput) -> String {
    let s = &run.summary;
    let n = sc.robots.len();
    let len = run.series.iter().map(Vec::len).min().unwrap_or(0);
    let idx = frame_indices(len, n);
    let index_of = |name: &str| sc.robots.iter().position(|r| r.name == name);
    let per = |f: &dyn Fn(&SeriesPoint) -> f64| -> Vec<f64> {
        idx.iter()
            .flat_map(|&k| run.series.iter().map(move |r| &r[k]))
            .map(f)
            .collect()
    };
    let data = Data {
        names: sc.robots.iter().map(|r| r.name.as_str()).collect(),
        leader: sc
            .robots
            .iter()
            .map(|r| r.leader.map_or(-1, |j| j as i64))
            .collect(),
        length: sc.robots.iter().map(|r| r.body.length).collect(),
        width: sc.robots.iter().map(|r| r.body.width).collect(),
        followers: s
            .followers
            .iter()
            .filter_map(|f| {
                Some(Follower {
                    robot: index_of(&f.name)?,
                    bound: f.bound,
                    sampled_bound: f.sampled_bound,
                    window: f.steady_window.map(|w| [w.from, w.to]),
                })
            })
            .collect(),
        t: idx
            .iter()
            .map(|&k| run.series.first().map_or(0.0, |r| r[k].t))
            .collect(),
        x: per(&|p| round_to(p.x, 4)),
        y: per(&|p| round_to(p.y, 4)),
        theta: per(&|p| round_to(p.theta, 3)),
        ex: per(&|p| sig3(p.e_p()[0])),
        ey: per(&|p| sig3(p.e_p()[1])),
        a: per(&|p| sig3(p.a)),
        omega: per(&|p| sig3(p.omega)),
        limited: idx
            .iter()
            .flat_map(|&k| run.series.iter().map(move |r| r[k].limited))
            .collect(),
        reference: idx
            .iter()
            .filter_map(|&k| run.reference_path.get(k))
            .map(|p| [round_to(p[0], 4), round_to(p[1], 4)])
            .collect(),
        collisions: s
            .collisions
            .iter()
            .filter_map(|c| {
                Some(Event {
                    t: c.time,
                    pair: [index_of(&c.pair[0])?, index_of(&c.pair[1])?],
                    value: c.impulse,
                })
            })
            .collect(),
        closest: s
            .min_distance
            .zip(s.min_distance_at.as_ref())
            .and_then(|(d, at)| {
                Some(Event {
                    t: at.time,
                    pair: [index_of(&at.pair[0])?, index_of(&at.pair[1])?],
                    value: d,
                })
            }),
        proximity: s.proximity,
        control_period: sc.control_period,
    };
    script_safe(&serde_json::to_string(&data).unwrap_or_else(|_| "null".into()))
}

/// JSON text made safe inside a `<script>` element: every `<` (which JSON has only inside
/// strings) as `\u003c`, so no robot name can close the element.
fn script_safe(json: &str) -> String {
    json.replace('<', "\\u003c")
}

/// The replay section: the controls, the two canvases, the data and the viewer.
pub fn section(h: &mut String, sc: &Scenario, run: &RunOutput) {
    *h += "<h2>Replay</h2>\n<div id=\"replay\">\
           <div class=\"controls\"><button id=\"replay-play\" type=\"button\">play</button> \
           <input id=\"replay-slider\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" \
           style=\"width:40%\"> <label>speed <select id=\"replay-speed\">\
           <option value=\"1\">1x</option><option value=\"5\" selected>5x</option>\
           <option value=\"20\">20x</option><option value=\"60\">60x</option></select></label> \
           <label>view <select id=\"replay-view\"><option value=\"follow\" selected>follow \
           the formation</option><option value=\"whole\">the whole run</option></select></label> \
           <span id=\"replay-time\"></span></div>\n\
           <canvas id=\"replay-arena\" width=\"960\" height=\"560\"></canvas>\n\
           <div id=\"replay-info\">Hover or click a robot for its values.</div>\n\
           <canvas id=\"replay-plot\" width=\"960\" height=\"300\"></canvas>\n\
           <p id=\"replay-notes\"><small></small></p></div>\n";
    *h += "<script id=\"replay-data\" type=\"application/json\">";
    *h += &data_json(sc, run);
    *h += "</script>\n<script>\n";
    *h += SCRIPT;
    *h += "\n</script>\n";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_capped_by_count_and_budget() {
        assert_eq!(frame_indices(0, 3), Vec::<usize>::new());
        assert_eq!(frame_indices(1, 3), vec![0]);
        let f = frame_indices(4000, 3);
        assert_eq!(f.len(), MAX_FRAMES);
        assert_eq!((f[0], *f.last().unwrap()), (0, 3999));
        assert!(f.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(frame_indices(4000, 1000).len(), 100);
        assert_eq!(frame_indices(4000, 100_000).len(), MIN_FRAMES);
        assert_eq!(frame_indices(50, 3), (0..50).collect::<Vec<_>>());
    }

    #[test]
    fn names_cannot_close_the_script_element() {
        let json = serde_json::to_string(&["</script><b>"]).unwrap();
        let safe = script_safe(&json);
        assert!(!safe.contains('<'));
        let back: Vec<String> = serde_json::from_str(&safe).unwrap();
        assert_eq!(back, ["</script><b>"]);
    }

    #[test]
    fn rounding_keeps_non_finite_values() {
        assert_eq!(round_to(1.234_56, 4), 1.2346);
        assert!(round_to(f64::NAN, 4).is_nan());
        assert_eq!(sig3(0.001_234_5), 0.001_23);
    }
}
