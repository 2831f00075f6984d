//! JSON result files: any `serde` value to pretty-printed JSON and back.
//!
//! Note that JSON has no NaN or infinity: `serde_json` writes non-finite `f64` as `null`.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::error::IoError;

/// Pretty-printed JSON text of `value`.
pub fn to_json_string<T: Serialize + ?Sized>(value: &T) -> Result<String, IoError> {
    Ok(serde_json::to_string_pretty(value)?)
}

/// Write `value` as pretty-printed JSON (with a trailing newline) to `path`.
pub fn write_json<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), IoError> {
    let mut text = to_json_string(value)?;
    text.push('\n');
    std::fs::write(path, text).map_err(|e| IoError::io(path, e))
}

/// Read a JSON file into a `T`; parse errors name the file, line and column.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::io(path, e))?;
    serde_json::from_str(&text).map_err(|source| IoError::JsonFile { path: path.into(), source })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    #[test]
    fn round_trip_and_errors() {
        let dir = std::env::temp_dir().join(format!("activeweave-io-json-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("r.json");
        let value: BTreeMap<String, Vec<f64>> =
            [("step_m".to_string(), vec![1e-3, 0.1 + 0.2])].into();
        write_json(&path, &value).unwrap();
        let back: BTreeMap<String, Vec<f64>> = read_json(&path).unwrap();
        assert_eq!(back, value);

        std::fs::write(&path, "{\"a\": [1, 2,, 3]}").unwrap();
        let e = read_json::<BTreeMap<String, Vec<f64>>>(&path).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("JSON error in `{}`: expected value at line 1 column 13", path.display())
        );
        let e = read_json::<f64>(&dir.join("none.json")).unwrap_err();
        crate::io::error::assert_not_found(&e, &dir.join("none.json"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
