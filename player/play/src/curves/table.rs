//! Weight curves as files: CSV (`time_s` and one column per shape) and JSON.
//!
//! CSV: a header `time_s,NAME,...` (the rig's names in its order), then one row per frame:
//! the time in seconds with 6 decimals and each weight in [0, 1] with 4.
//!
//! JSON: `{"rig": "arkit", "fps": 30.0, "names": [...], "frames": [{"time_s": 0.0, "weights":
//! [...]}, ...]}`, weights rounded to 4 decimals, one array per frame in the order of `names`.

use serde_json::{Value, json};

use super::{Curves, CurvesError};
use crate::cmd::fixed;

fn round4(x: f32) -> f64 {
    (x as f64 * 1e4).round() / 1e4
}

/// The CSV text.
pub fn to_csv(c: &Curves) -> String {
    let mut s = String::from("time_s");
    for n in &c.names {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    for (t, w) in c.times.iter().zip(&c.weights) {
        s.push_str(&fixed(*t, 6));
        for x in w {
            s.push(',');
            s.push_str(&fixed(*x as f64, 4));
        }
        s.push('\n');
    }
    s
}

/// The JSON text (pretty-printed, one frame per line).
pub fn to_json(c: &Curves, rig: &str) -> String {
    let frames: Vec<String> = c
        .times
        .iter()
        .zip(&c.weights)
        .map(|(t, w)| {
            let v = json!({
                "time_s": (t * 1e6).round() / 1e6,
                "weights": w.iter().map(|&x| round4(x)).collect::<Vec<f64>>(),
            });
            format!("    {v}")
        })
        .collect();
    format!(
        "{{\n  \"rig\": {},\n  \"fps\": {},\n  \"names\": {},\n  \"frames\": [\n{}\n  ]\n}}\n",
        Value::from(rig),
        Value::from(c.fps),
        Value::from(c.names.clone()),
        frames.join(",\n")
    )
}

fn bad(s: impl Into<String>) -> CurvesError {
    CurvesError::Parse(s.into())
}

/// Reads the CSV back (`fps` is not in it: pass the one it was written with).
pub fn from_csv(text: &str, fps: f64) -> Result<Curves, CurvesError> {
    let mut lines = text.lines();
    let head = lines.next().ok_or_else(|| bad("empty CSV"))?;
    let mut cols = head.split(',');
    if cols.next() != Some("time_s") {
        return Err(bad("the first column is not time_s"));
    }
    let names: Vec<String> = cols.map(str::to_string).collect();
    let mut times = Vec::new();
    let mut weights = Vec::new();
    for (n, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != names.len() + 1 {
            return Err(bad(format!("row {} has {} cells", n + 2, cells.len())));
        }
        let num = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| bad(format!("row {}: {s:?} is not a number", n + 2)))
        };
        times.push(num(cells[0])?);
        weights.push(
            cells[1..]
                .iter()
                .map(|c| num(c).map(|x| x as f32))
                .collect::<Result<Vec<f32>, _>>()?,
        );
    }
    Ok(Curves {
        names,
        fps,
        times,
        weights,
    })
}

/// The items of the JSON array `v`, each read by `item`; the error `missing` when `v` is not an
/// array, `bad_item` when `item` gives `None` for one of them.
fn array_of<T>(
    v: &Value,
    missing: &str,
    bad_item: &str,
    item: impl Fn(&Value) -> Option<T>,
) -> Result<Vec<T>, CurvesError> {
    v.as_array()
        .ok_or_else(|| bad(missing))?
        .iter()
        .map(|x| item(x).ok_or_else(|| bad(bad_item)))
        .collect()
}

/// Reads the JSON back.
pub fn from_json(text: &str) -> Result<Curves, CurvesError> {
    let v: Value = serde_json::from_str(text).map_err(|e| bad(format!("not JSON: {e}")))?;
    let names = array_of(&v["names"], "no names", "a name is not text", |n| {
        n.as_str().map(str::to_string)
    })?;
    let fps = v["fps"].as_f64().ok_or_else(|| bad("no fps"))?;
    let mut times = Vec::new();
    let mut weights = Vec::new();
    for f in v["frames"].as_array().ok_or_else(|| bad("no frames"))? {
        times.push(
            f["time_s"]
                .as_f64()
                .ok_or_else(|| bad("a frame has no time_s"))?,
        );
        let w = array_of(
            &f["weights"],
            "a frame has no weights",
            "a weight is not a number",
            |x| x.as_f64().map(|x| x as f32),
        )?;
        if w.len() != names.len() {
            return Err(bad("a frame's weights do not match the names"));
        }
        weights.push(w);
    }
    Ok(Curves {
        names,
        fps,
        times,
        weights,
    })
}
