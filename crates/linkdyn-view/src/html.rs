//! The page: one HTML file with the scene, the script and the style inline (no network,
//! no external file), arrays as base64 little-endian floats.

use crate::scene::Scene;
use base64::Engine;
use serde_json::{json, Value};

const TEMPLATE: &str = include_str!("../assets/viewer.html");
const SCRIPT: &str = include_str!("../assets/viewer.js");

fn b64_f32(values: &[f64]) -> Value {
    let bytes: Vec<u8> = values
        .iter()
        .flat_map(|v| (*v as f32).to_le_bytes())
        .collect();
    Value::String(base64::engine::general_purpose::STANDARD.encode(bytes))
}

fn b64_f64(values: &[f64]) -> Value {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    Value::String(base64::engine::general_purpose::STANDARD.encode(bytes))
}

/// The scene as the page's JSON: times in float64 (a 100 s run at 0.5 ms steps needs more
/// than float32's 24 bits), everything else in float32 (2e-8 m on a 0.3 m mechanism).
pub fn scene_json(scene: &Scene) -> Value {
    json!({
        "title": scene.title,
        "frames": scene.t.len(),
        "t": b64_f64(&scene.t),
        "magnification": scene.magnification,
        "joints": scene.joints.iter().map(|j| json!({
            "name": j.name, "ground": j.ground, "x": b64_f32(&j.x), "y": b64_f32(&j.y),
        })).collect::<Vec<_>>(),
        "bodies": scene.bodies.iter().map(|b| json!({
            "name": b.name, "from": b.from, "to": b.to, "shapes": b.shapes,
            "modal": b.modal.iter().map(|q| b64_f32(q)).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "clearances": scene.clearances.iter().map(|c| json!({
            "name": c.name, "joint": c.joint, "model": c.model, "clearance": c.clearance,
            "x": b64_f32(&c.x), "y": b64_f32(&c.y),
            "force": (!c.force.is_empty()).then(|| b64_f32(&c.force)),
        })).collect::<Vec<_>>(),
        "plots": scene.plots.iter().map(|p| json!({
            "name": p.name, "unit": p.unit, "low": b64_f32(&p.low), "high": b64_f32(&p.high),
        })).collect::<Vec<_>>(),
    })
}

/// Text safe inside an HTML element (`<`, `>`, `&` as entities).
fn escape_html(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The self-contained page of `scene`.
pub fn page(scene: &Scene) -> String {
    // `<` never appears raw inside the JSON, so no `</script>` can end the block early.
    let data = scene_json(scene).to_string().replace('<', "\\u003c");
    TEMPLATE
        .replace("__TITLE__", &escape_html(&scene.title))
        .replace("__SCRIPT__", SCRIPT)
        .replace("__DATA__", &data)
}
