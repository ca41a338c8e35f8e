//! The JSON Schemas of run.mcap, by schema name: Foxglove's names, field names and types for the
//! `foxglove.*` ones (only the fields written are described), the testbench's own for the
//! numeric channels.

use serde_json::{Value, json};

fn number() -> Value {
    json!({"type": "number"})
}
fn object(title: &str, props: Value) -> Value {
    json!({"title": title, "type": "object", "properties": props})
}
fn time(title: &str) -> Value {
    object(
        title,
        json!({"sec": {"type": "integer", "minimum": 0},
               "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}}),
    )
}
fn vector3() -> Value {
    object(
        "foxglove.Vector3",
        json!({"x": number(), "y": number(), "z": number()}),
    )
}
fn quaternion() -> Value {
    object(
        "foxglove.Quaternion",
        json!({"x": number(), "y": number(), "z": number(), "w": number()}),
    )
}
fn pose() -> Value {
    object(
        "foxglove.Pose",
        json!({"position": vector3(), "orientation": quaternion()}),
    )
}
fn color() -> Value {
    object(
        "foxglove.Color",
        json!({"r": number(), "g": number(), "b": number(), "a": number()}),
    )
}
fn array(items: Value) -> Value {
    json!({"type": "array", "items": items})
}
fn numbers(title: &str, fields: &[&str]) -> Value {
    let props: serde_json::Map<String, Value> =
        fields.iter().map(|f| (f.to_string(), number())).collect();
    object(title, Value::Object(props))
}

pub fn pose_in_frame() -> Value {
    object(
        "foxglove.PoseInFrame",
        json!({"timestamp": time("foxglove.Time"), "frame_id": {"type": "string"},
               "pose": pose()}),
    )
}

pub fn frame_transform() -> Value {
    object(
        "foxglove.FrameTransform",
        json!({"timestamp": time("foxglove.Time"),
               "parent_frame_id": {"type": "string"},
               "child_frame_id": {"type": "string"},
               "translation": vector3(), "rotation": quaternion()}),
    )
}

pub fn scene_update() -> Value {
    let cube = object(
        "foxglove.CubePrimitive",
        json!({"pose": pose(), "size": vector3(), "color": color()}),
    );
    let cylinder = object(
        "foxglove.CylinderPrimitive",
        json!({"pose": pose(), "size": vector3(), "bottom_scale": number(),
               "top_scale": number(), "color": color()}),
    );
    let key_value = object(
        "foxglove.KeyValuePair",
        json!({"key": {"type": "string"}, "value": {"type": "string"}}),
    );
    let any = json!({"type": "object"});
    let entity = object(
        "foxglove.SceneEntity",
        json!({"timestamp": time("foxglove.Time"), "frame_id": {"type": "string"},
               "id": {"type": "string"}, "lifetime": time("foxglove.Duration"),
               "frame_locked": {"type": "boolean"}, "metadata": array(key_value),
               "arrows": array(any.clone()), "cubes": array(cube),
               "spheres": array(any.clone()), "cylinders": array(cylinder),
               "lines": array(any.clone()), "triangles": array(any.clone()),
               "texts": array(any.clone()), "models": array(any.clone())}),
    );
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        json!({"timestamp": time("foxglove.Time"), "type": {"type": "integer"},
               "id": {"type": "string"}}),
    );
    object(
        "foxglove.SceneUpdate",
        json!({"deletions": array(deletion), "entities": array(entity)}),
    )
}

pub fn state() -> Value {
    numbers(
        "testbench.State",
        &["t", "x", "y", "theta", "v", "vx", "vy", "omega"],
    )
}

pub fn command() -> Value {
    let mut s = numbers("testbench.Command", &["t", "a", "omega_cmd", "u1", "u2"]);
    for f in ["limited", "v_guard", "wheel_sat"] {
        s["properties"][f] = json!({"type": "integer", "minimum": 0});
    }
    s
}

pub fn error() -> Value {
    numbers(
        "testbench.Error",
        &[
            "t",
            "e_px",
            "e_py",
            "e_vx",
            "e_vy",
            "m_e_px",
            "m_e_py",
            "m_e_vx",
            "m_e_vy",
            "norm_e_p",
            "desired_x",
            "desired_y",
            "bound",
        ],
    )
}

pub fn contact() -> Value {
    object(
        "testbench.Contact",
        json!({"time": number(), "impulse": number(),
               "pair": {"type": "array", "items": {"type": "string"},
                        "minItems": 2, "maxItems": 2}}),
    )
}

/// Every schema the file carries: (name, schema).
pub fn all() -> [(&'static str, Value); 7] {
    [
        ("foxglove.PoseInFrame", pose_in_frame()),
        ("foxglove.FrameTransform", frame_transform()),
        ("foxglove.SceneUpdate", scene_update()),
        ("testbench.State", state()),
        ("testbench.Command", command()),
        ("testbench.Error", error()),
        ("testbench.Contact", contact()),
    ]
}
