//! `transferMeshes`: the same job as `transferGarment` for callers that already hold their
//! meshes as flat typed arrays (no glTF on the way in).

use js_sys::{Array, Float32Array, Function, Int32Array, Object, Reflect, Uint16Array, Uint32Array};
use regrade_core::{Character, Garment};
use regrade_formats::DressedCharacter;
use regrade_job::{run_job_on_characters, JobGarment, JobOptions};
use wasm_bindgen::prelude::*;

use crate::errors::coded_error;
use crate::transfer::{job_output, parse_options, progress_callback, with_clock};

fn get(object: &JsValue, key: &str) -> JsValue {
    Reflect::get(object, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
}

fn bad(what: &str) -> JsValue {
    coded_error("bad_input", &format!("transferMeshes: {what}"))
}

fn f32s(object: &JsValue, key: &str, what: &str) -> Result<Vec<f32>, JsValue> {
    get(object, key).dyn_into::<Float32Array>().map(|a| a.to_vec()).map_err(|_| bad(&format!("{what}.{key} must be a Float32Array")))
}

fn u32s(object: &JsValue, key: &str, what: &str) -> Result<Vec<u32>, JsValue> {
    get(object, key).dyn_into::<Uint32Array>().map(|a| a.to_vec()).map_err(|_| bad(&format!("{what}.{key} must be a Uint32Array")))
}

/// `{ positions, indices, jointNames, jointParents, jointPositions, skinJoints?, skinWeights? }`.
fn character(object: &JsValue, what: &str) -> Result<Character, JsValue> {
    let names: Vec<String> = get(object, "jointNames")
        .dyn_into::<Array>()
        .map_err(|_| bad(&format!("{what}.jointNames must be an array of strings")))?
        .iter()
        .map(|n| n.as_string().ok_or_else(|| bad(&format!("{what}.jointNames must be an array of strings"))))
        .collect::<Result<_, _>>()?;
    let parents: Vec<i32> = get(object, "jointParents")
        .dyn_into::<Int32Array>()
        .map(|a| a.to_vec())
        .map_err(|_| bad(&format!("{what}.jointParents must be an Int32Array (-1 for a root)")))?;
    let mut c = Character::from_flat(
        &f32s(object, "positions", what)?,
        &u32s(object, "indices", what)?,
        &names,
        &parents,
        &f32s(object, "jointPositions", what)?,
    )
    .ok_or_else(|| bad(&format!("{what}: array lengths disagree or an index is out of range")))?;
    let joints = get(object, "skinJoints");
    if !joints.is_undefined() {
        let joints = joints.dyn_into::<Uint16Array>().map_err(|_| bad(&format!("{what}.skinJoints must be a Uint16Array")))?.to_vec();
        let weights = f32s(object, "skinWeights", what)?;
        if joints.len() != 4 * c.body.vertex_count() || weights.len() != joints.len() {
            return Err(bad(&format!("{what}: skinJoints and skinWeights need 4 entries per vertex")));
        }
        c.skin_weights = Some((0..c.body.vertex_count()).map(|v| [0, 1, 2, 3].map(|k| (joints[4 * v + k], weights[4 * v + k]))).collect());
    }
    Ok(c)
}

fn dressed(character: Character) -> DressedCharacter {
    DressedCharacter { character, body_name: "body".into(), body_choice: "given as arrays".into(), garment_meshes: Vec::new(), body_extras: None }
}

/// Runs one transfer on flat arrays (metres, Y up). `source` and `target` are
/// `{ positions: Float32Array, indices: Uint32Array, jointNames: string[], jointParents:
/// Int32Array, jointPositions: Float32Array, skinJoints?: Uint16Array, skinWeights?:
/// Float32Array }`; `source.garments` is `[{ name, positions, indices, uv?: Float32Array }]`
/// (uv in metres: the source patterns). Returns what `transferGarment` returns.
#[wasm_bindgen(js_name = transferMeshes)]
pub fn transfer_meshes(source: JsValue, target: JsValue, options: &str, on_progress: Option<Function>, clock: Option<Function>) -> Result<Object, JsValue> {
    let mut job_options: JobOptions = parse_options(options)?;
    let garments: Vec<JobGarment> = get(&source, "garments")
        .dyn_into::<Array>()
        .map_err(|_| bad("source.garments must be an array"))?
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let what = format!("source.garments[{i}]");
            let name = get(&g, "name").as_string().unwrap_or_else(|| format!("garment{}", i + 1));
            let uv = get(&g, "uv");
            let uv = if uv.is_undefined() { None } else { Some(f32s(&g, "uv", &what)?) };
            let garment = Garment::from_flat(name, &f32s(&g, "positions", &what)?, &u32s(&g, "indices", &what)?, uv.as_deref())
                .ok_or_else(|| bad(&format!("{what}: array lengths disagree or an index is out of range")))?;
            Ok(JobGarment::new(garment))
        })
        .collect::<Result<_, JsValue>>()?;
    let source = dressed(character(&source, "source")?);
    let target = dressed(character(&target, "target")?);
    with_clock(clock, &mut job_options, |job_options| {
        let output = run_job_on_characters(source, garments, target, job_options, &mut progress_callback(on_progress.as_ref()));
        output.map(job_output).map_err(|e| coded_error(e.code(), &e.to_string()))
    })
}
