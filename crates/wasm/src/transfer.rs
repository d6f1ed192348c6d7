//! `transferGarment`: one whole Regrade job (`regrade-job`) from GLB bytes to the graded
//! GLB, the SVG patterns and the report, with a progress callback.

use std::ops::ControlFlow;

use js_sys::{Array, Float32Array, Function, Object, Reflect, Uint8Array};
use regrade_job::{run_job, JobInput, JobOptions, JobOutput, JobProgress};
use wasm_bindgen::prelude::*;

use crate::errors::coded_error;

fn set(object: &Object, key: &str, value: impl Into<JsValue>) {
    let _ = Reflect::set(object, &JsValue::from_str(key), &value.into());
}

fn flat(points: &[glam::Vec3]) -> Float32Array {
    let flat: Vec<f32> = points.iter().flat_map(|p| p.to_array()).collect();
    // A copy owned by JS (never a view into wasm memory): safe to transfer.
    Float32Array::from(&flat[..])
}

fn progress_object(p: &JobProgress<'_>) -> Object {
    let o = Object::new();
    match p {
        JobProgress::Transfer { progress, garment_name, garment_positions } => {
            set(&o, "phase", progress.phase.name());
            set(&o, "garment", *garment_name);
            set(&o, "layer", progress.layer as u32);
            set(&o, "layerCount", progress.layer_count as u32);
            set(&o, "iteration", progress.iteration as u32);
            set(&o, "collisionStep", progress.collision_step as u32);
            set(&o, "totalIterations", progress.total_iterations as u32);
            set(&o, "collisionsLeft", progress.collisions_left as u32);
            if let Some(steps) = progress.collision_steps_left {
                set(&o, "collisionStepsLeft", steps as u32);
            }
            let energy = Object::new();
            set(&energy, "shape", progress.energy.shape);
            set(&energy, "relativeLocation", progress.energy.relative_location);
            set(&energy, "fit", progress.energy.fit);
            set(&energy, "total", progress.energy.total);
            set(&o, "energy", energy);
            set(&o, "positions", flat(garment_positions));
        }
        JobProgress::Graded { garment, garment_count, name, positions } => {
            set(&o, "phase", "graded");
            set(&o, "garment", *name);
            set(&o, "layer", *garment as u32);
            set(&o, "layerCount", *garment_count as u32);
            set(&o, "positions", flat(positions));
        }
        JobProgress::Patterns { garment, garment_count } => {
            set(&o, "phase", "patterns");
            set(&o, "layer", *garment as u32);
            set(&o, "layerCount", *garment_count as u32);
        }
    }
    o
}

/// The job's progress closure over an optional JS callback; `false` from it (or a throw)
/// cancels.
pub(crate) fn progress_callback(callback: Option<&Function>) -> impl FnMut(&JobProgress<'_>) -> ControlFlow<()> + '_ {
    move |p| {
        if let Some(callback) = callback {
            match callback.call1(&JsValue::NULL, &progress_object(p)) {
                Ok(answer) if answer == JsValue::FALSE => return ControlFlow::Break(()),
                Err(_) => return ControlFlow::Break(()),
                _ => {}
            }
        }
        ControlFlow::Continue(())
    }
}

pub(crate) fn parse_options(options: &str) -> Result<JobOptions, JsValue> {
    let json: serde_json::Value = serde_json::from_str(if options.trim().is_empty() { "{}" } else { options })
        .map_err(|e| coded_error("bad_option", &format!("options are not valid JSON: {e}")))?;
    JobOptions::from_json(&json).map_err(|e| coded_error(e.code(), &e.to_string()))
}

/// `{ glb, svg?, report (JSON text), garments: [{ name, positions, deviationDeg, baselines? }] }`
/// for JavaScript: each garment's positions and per-triangle normal deviation (degrees), and
/// `baselines` `{ proportional, skinning, axis }` of `{ positions, deviationDeg }` when measured.
pub(crate) fn job_output(output: JobOutput) -> Object {
    let o = Object::new();
    set(&o, "glb", Uint8Array::from(&output.glb[..]));
    if let Some(svg) = output.svg {
        set(&o, "svg", svg);
    }
    set(&o, "report", serde_json::to_string(&output.report).unwrap_or_default());
    let garments = Array::new();
    for garment in &output.garments {
        let g = Object::new();
        set(&g, "name", garment.name.as_str());
        set(&g, "positions", flat(&garment.positions));
        set(&g, "deviationDeg", Float32Array::from(&garment.deviation_deg[..]));
        if let Some(b) = &garment.baselines {
            let baselines = Object::new();
            for (method, (positions, deviation)) in [("proportional", &b.proportional), ("skinning", &b.skinning), ("axis", &b.axis)] {
                let m = Object::new();
                set(&m, "positions", flat(positions));
                set(&m, "deviationDeg", Float32Array::from(&deviation[..]));
                set(&baselines, method, m);
            }
            set(&g, "baselines", baselines);
        }
        garments.push(&g);
    }
    set(&o, "garments", garments);
    o
}

thread_local! {
    static CLOCK: std::cell::RefCell<Option<Function>> = const { std::cell::RefCell::new(None) };
}

/// The caller's clock (milliseconds, e.g. `performance.now`) in seconds.
fn js_clock() -> f64 {
    CLOCK.with(|c| {
        c.borrow().as_ref().and_then(|f| f.call0(&JsValue::NULL).ok()).and_then(|v| v.as_f64()).map_or(0.0, |ms| ms / 1000.0)
    })
}

/// Runs `body` with the caller's clock installed for the job's timings.
pub(crate) fn with_clock<T>(clock: Option<Function>, options: &mut JobOptions, body: impl FnOnce(&JobOptions) -> T) -> T {
    if let Some(clock) = clock {
        CLOCK.with(|c| *c.borrow_mut() = Some(clock));
        options.transfer.clock = Some(js_clock);
    }
    let result = body(options);
    CLOCK.with(|c| *c.borrow_mut() = None);
    result
}

/// Runs one transfer. `source` is the dressed source character, `target` the target
/// character, `garments` an array of further garment GLBs (`Uint8Array`), `options` a JSON
/// string (see `JobOptions::from_json`; `"{}"` for the defaults). `onProgress`, when given,
/// is called at every phase change and iteration with `{ phase, garment, layer, layerCount,
/// iteration, collisionStep, collisionsLeft, energy, positions }`; returning `false` from it
/// cancels the job. Returns `{ glb: Uint8Array, svg?: string, report: string }` (the report
/// as JSON text). Throws an `Error` with a `code` on failure.
#[wasm_bindgen(js_name = transferGarment)]
pub fn transfer_garment(
    source: &[u8],
    target: &[u8],
    garments: Array,
    options: &str,
    on_progress: Option<Function>,
    clock: Option<Function>,
) -> Result<Object, JsValue> {
    let mut job_options = parse_options(options)?;
    let garment_bytes: Vec<Vec<u8>> = garments.iter().map(|g| Uint8Array::new(&g).to_vec()).collect();
    let garment_refs: Vec<&[u8]> = garment_bytes.iter().map(Vec::as_slice).collect();
    let input = JobInput { source, target, garments: &garment_refs };
    with_clock(clock, &mut job_options, |job_options| {
        let output = run_job(&input, job_options, &mut progress_callback(on_progress.as_ref()));
        output.map(job_output).map_err(|e| coded_error(e.code(), &e.to_string()))
    })
}

/// How a job with these `options` (JSON) would match the bones of `source` and `target`
/// (GLB bytes), without running it: the report's `bone_matching` with the matched `bones`
/// and each side's joint count, as JSON text. Throws like `transferGarment` would
/// (`skeleton_mismatch` naming the missing essential bones, `bad_gltf`, …).
#[wasm_bindgen(js_name = matchBones)]
pub fn match_bones(source: &[u8], target: &[u8], options: &str) -> Result<String, JsValue> {
    let job_options = parse_options(options)?;
    regrade_job::match_bones(source, target, &job_options).map(|v| serde_json::to_string(&v).unwrap_or_default()).map_err(|e| coded_error(e.code(), &e.to_string()))
}

/// Runs warm-up job `index` (`regrade_job::warm_up`: a small synthetic skirt graded onto a
/// synthetic body, the whole job, output discarded; 0 and 1 exist) so the engine has compiled the
/// hot code optimised before the first transfer; false when there is no such job. Throws like
/// `transferGarment` on failure.
#[wasm_bindgen(js_name = warmUp)]
pub fn warm_up(index: usize) -> Result<bool, JsValue> {
    regrade_job::warm_up(index).map(|output| output.is_some()).map_err(|e| coded_error(e.code(), &e.to_string()))
}
