//! Design overrides by key path on a problem's TOML tree: `load.payload`,
//! `actuators[0].spring.free_length`, `solver.equilibrium.relative_tolerance`.
//!
//! The problem is parsed once, serialized back to a full JSON tree (every defaulted key
//! present, unset optional keys as `null`), and each override replaces one existing value
//! there before the tree is deserialized again; so every key of the problem format can be
//! overridden, and a path that names no key is an error listing the keys that exist at the
//! level where it fails. (Sections a problem leaves out entirely, `[optimize]`, `[path]` and
//! `gait.friction`, have no keys to override: write them in the problem file.) Under `robot`, a key
//! of the generator (`robot.refinement`) is looked up in the generator's table
//! (`robot.corner.refinement`) and, for the legged robots and the cube, in its `weave` table.

use super::StudyError;
use crate::modal::EigenSolver;
use serde_json::Value;

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Step {
    Key(String),
    Index(usize),
}

/// Splits `a.b[2].c` into steps; `Err` names what is malformed.
fn parse_path(path: &str) -> Result<Vec<Step>, StudyError> {
    let bad = |reason: &str| StudyError::BadPath { path: path.to_string(), reason: reason.into() };
    let mut steps = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return Err(bad("empty key"));
        }
        steps.push(Step::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(|| bad("`[` without `]`"))?;
            let index: usize = rest[1..close]
                .parse()
                .map_err(|_| bad("an index must be a non-negative integer, e.g. `actuators[0]`"))?;
            steps.push(Step::Index(index));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(bad("text after `]` must start with `.` or `[`"));
            }
        }
    }
    Ok(steps)
}

/// The type of a value with its article, for messages (`a float`, `an integer`).
pub fn type_name(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Number(n) if n.is_f64() => "a float",
        Value::Number(_) => "an integer",
        Value::Bool(_) => "a boolean",
        Value::Null => "an unset optional value",
        Value::Array(_) => "an array",
        Value::Object(_) => "a table",
    }
}

/// The value at `steps` in `root` (mutable), or the error at the first step that fails.
fn locate<'v>(
    root: &'v mut Value,
    steps: &[Step],
    path: &str,
) -> Result<&'v mut Value, StudyError> {
    let mut here = root;
    let mut done = String::new();
    for step in steps {
        let at =
            if done.is_empty() { "at the top level".to_string() } else { format!("in `{done}`") };
        here = match (step, here) {
            (Step::Key(k), Value::Object(t)) => {
                let mut known: Vec<&str> = t.keys().map(String::as_str).collect();
                known.sort_unstable();
                let known = known.join(", ");
                match t.get_mut(k) {
                    Some(v) => v,
                    None => {
                        return Err(StudyError::UnknownKey {
                            path: path.to_string(),
                            key: k.clone(),
                            at,
                            known,
                        })
                    }
                }
            }
            (Step::Index(i), Value::Array(a)) => {
                let len = a.len();
                match a.get_mut(*i) {
                    Some(v) => v,
                    None => {
                        return Err(StudyError::IndexOutOfRange {
                            path: path.to_string(),
                            index: *i,
                            at,
                            len,
                        })
                    }
                }
            }
            (step, v) => {
                return Err(StudyError::NotContainer {
                    path: path.to_string(),
                    at: done.clone(),
                    found: type_name(v),
                    wanted: if matches!(step, Step::Key(_)) { "a table" } else { "an array" },
                })
            }
        };
        match step {
            Step::Key(k) if done.is_empty() => done = k.clone(),
            Step::Key(k) => done = format!("{done}.{k}"),
            Step::Index(i) => done = format!("{done}[{i}]"),
        }
    }
    Ok(here)
}

/// `robot.X` read as `robot.<generator>.X` or `robot.<generator>.weave.X` where `X` is not
/// a generator name.
fn robot_aliases(root: &Value, steps: &[Step]) -> Vec<Vec<Step>> {
    let mut out = vec![steps.to_vec()];
    let (Some(Step::Key(first)), Some(Step::Key(second))) = (steps.first(), steps.get(1)) else {
        return out;
    };
    let Some(Value::Object(robot)) = root.get("robot") else { return out };
    if first != "robot" || robot.contains_key(second) || robot.len() != 1 {
        return out;
    }
    let kind = robot.keys().next().cloned().unwrap_or_default();
    for inner in [vec![Step::Key(kind.clone())], vec![Step::Key(kind), Step::Key("weave".into())]] {
        let mut s = vec![steps[0].clone()];
        s.extend(inner);
        s.extend_from_slice(&steps[1..]);
        out.push(s);
    }
    out
}

/// Whether `new` may replace `old`: the same type, except that an integer may stand for a
/// float (`payload = 10`) and anything may set an unset optional value.
fn compatible(old: &Value, new: &Value) -> bool {
    old.is_null()
        || (type_name(old) == "a float" && type_name(new) == "an integer")
        || type_name(old) == type_name(new)
}

/// [`apply_override`], except that a missing last key of an existing table is added (a
/// section the problem leaves out, e.g. `gait.friction`); the returned error is what to
/// report if the problem then refuses the key as unknown.
pub fn apply_or_insert(
    root: &mut Value,
    path: &str,
    value: &toml::Value,
) -> Result<Option<StudyError>, StudyError> {
    match apply_override(root, path, value) {
        Err(e @ StudyError::UnknownKey { .. }) => {
            let steps = parse_path(path)?;
            let Some((Step::Key(last), parent)) = steps.split_last() else { return Err(e) };
            for candidate in robot_aliases(root, parent) {
                if let Ok(Value::Object(t)) = locate(root, &candidate, path) {
                    t.insert(last.clone(), serde_json::to_value(value)?);
                    return Ok(Some(e));
                }
            }
            Err(e)
        }
        r => r.map(|()| None),
    }
}

/// Replaces the value at `path` in `root` by `value` (an integer becomes a float where the
/// key holds a float). Errors: a malformed path, a key or index that does not exist, or a
/// value of another type.
pub fn apply_override(root: &mut Value, path: &str, value: &toml::Value) -> Result<(), StudyError> {
    let value = serde_json::to_value(value)?;
    let value = &value;
    let steps = parse_path(path)?;
    let candidates = robot_aliases(root, &steps);
    let mut first_error = None;
    for steps in &candidates {
        match locate(root, steps, path) {
            Ok(slot) => {
                if !compatible(slot, value) {
                    return Err(StudyError::WrongType {
                        path: path.to_string(),
                        found: type_name(value),
                        wanted: type_name(slot),
                    });
                }
                *slot = match (type_name(slot), value.as_f64()) {
                    ("a float", Some(x)) => serde_json::json!(x),
                    _ => value.clone(),
                };
                return Ok(());
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(first_error
        .unwrap_or_else(|| StudyError::BadPath { path: path.to_string(), reason: "no key".into() }))
}

/// Prefix of the modal pseudo-keys.
pub const MODES_PREFIX: &str = "modes.";

/// The modal settings of a point's `modes.*` overrides.
pub fn modal_overrides(
    overrides: &[(String, toml::Value)],
) -> Result<(EigenSolver, Option<usize>), String> {
    let mut solver = EigenSolver::Auto;
    let mut count = None;
    for (k, v) in overrides {
        match (k.strip_prefix(MODES_PREFIX), v) {
            (None, _) => {}
            (Some("solver"), toml::Value::String(s)) => {
                solver = match s.as_str() {
                    "dense" => EigenSolver::Dense,
                    "partial" => EigenSolver::Partial,
                    "auto" => EigenSolver::Auto,
                    _ => return Err(format!("modes.solver: `{s}` is not dense, partial or auto")),
                }
            }
            (Some("count"), toml::Value::Integer(n)) if *n > 0 => count = Some(*n as usize),
            (Some(name), v) => {
                return Err(format!(
                    "override `{k}`: the modal keys are modes.solver (\"dense\", \"partial\" or \
                     \"auto\") and modes.count (a positive integer); `{name}` = {v} is neither"
                ))
            }
        }
    }
    Ok((solver, count))
}

#[cfg(test)]
mod tests {
    use super::*;

    use toml::Value as T;

    fn tree() -> Value {
        serde_json::json!({
            "robot": { "corner": { "refinement": 1 } },
            "load": { "payload": 20.0 },
            "actuators": [{ "mirror": true, "from": { "face": "xy", "at": [0, 3] },
                            "installed_length": null }],
        })
    }

    #[test]
    fn replaces_nested_and_indexed_keys() {
        let mut t = tree();
        apply_override(&mut t, "load.payload", &T::Integer(30)).unwrap();
        assert_eq!(t["load"]["payload"], serde_json::json!(30.0));
        assert!(t["load"]["payload"].is_f64());
        apply_override(&mut t, "actuators[0].from.at[1]", &T::Integer(2)).unwrap();
        assert_eq!(t["actuators"][0]["from"]["at"][1], serde_json::json!(2));
        apply_override(&mut t, "robot.refinement", &T::Integer(3)).unwrap();
        assert_eq!(t["robot"]["corner"]["refinement"], serde_json::json!(3));
        apply_override(&mut t, "actuators[0].installed_length", &T::Float(0.035)).unwrap();
        assert_eq!(t["actuators"][0]["installed_length"], serde_json::json!(0.035));
    }

    #[test]
    fn bad_paths_give_exact_errors() {
        let mut t = tree();
        let msg = |p: &str, v: T| apply_override(&mut t.clone(), p, &v).unwrap_err().to_string();
        assert_eq!(
            msg("load.paylod", T::Integer(1)),
            "override `load.paylod`: no key `paylod` in `load` (keys there: payload)"
        );
        assert_eq!(
            msg("actuators[3].mirror", T::Boolean(true)),
            "override `actuators[3].mirror`: index 3 out of range in `actuators` (length 1)"
        );
        assert_eq!(
            msg("load.payload.x", T::Integer(1)),
            "override `load.payload.x`: `load.payload` is a float, not a table"
        );
        assert_eq!(
            msg("load.payload", T::String("heavy".into())),
            "override `load.payload`: a string cannot replace a float"
        );
        assert_eq!(
            msg("load..payload", T::Integer(1)),
            "override `load..payload`: malformed key path: empty key"
        );
        assert_eq!(
            msg("actuators[x]", T::Integer(1)),
            "override `actuators[x]`: malformed key path: an index must be a non-negative \
             integer, e.g. `actuators[0]`"
        );
        t = tree();
        assert_eq!(
            apply_override(&mut t, "gait.cycles", &T::Integer(1)).unwrap_err().to_string(),
            "override `gait.cycles`: no key `gait` at the top level (keys there: actuators, \
             load, robot)"
        );
    }
}
