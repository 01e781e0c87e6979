//! `--set path=value` overrides, applied to the scene's TOML table before it is typed: the
//! first segment names a table (`camera`, `integrator`, `environment`) or a shape or
//! `[[light]]` by name, the rest the key within it.

use super::error::SceneError;

/// Parses a `--set` value: a TOML value (`0.05`, `64`, `true`, `"x"`, `[0, 0, 1]`), else
/// comma-separated numbers (`0,0,3`), else a bare string.
pub fn parse_value(text: &str) -> toml::Value {
    let text = text.trim();
    if let Ok(t) = toml::from_str::<toml::Table>(&format!("v = {text}"))
        && let Some(v) = t.get("v")
    {
        return v.clone();
    }
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() > 1 {
        let nums: Option<Vec<toml::Value>> = parts
            .iter()
            .map(|p| p.trim().parse::<f64>().ok().map(toml::Value::Float))
            .collect();
        if let Some(nums) = nums {
            return toml::Value::Array(nums);
        }
    }
    toml::Value::String(text.to_string())
}

/// Applies `path=value` to the raw scene table. The first segment names a table
/// (`camera`, `integrator`, `environment`), a shape or a `[[light]]` by name; the rest is
/// the key within it (`light.radius`, `light.material.albedo`, `camera.width`).
pub fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), SceneError> {
    let (path, value) = assignment.split_once('=').ok_or_else(|| {
        SceneError(format!(
            "--set: must be path=value (e.g. light.radius=0.05), got {assignment}"
        ))
    })?;
    let path = path.trim();
    let segments: Vec<&str> = path.split('.').collect();
    if segments.len() < 2 || segments.iter().any(|s| s.is_empty()) {
        return Err(SceneError(format!(
            "--set: path must be name.key (e.g. light.radius), got {path}"
        )));
    }
    let value = parse_value(value);
    let head = segments[0];
    let target: &mut toml::Table = match head {
        "camera" | "integrator" | "environment" => table
            .entry(head)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| SceneError(format!("{head}: must be a table")))?,
        _ => {
            let names = object_names(table);
            let mut location: Option<(&str, usize)> = None;
            for key in ["shape", "light"] {
                if location.is_none()
                    && let Some(toml::Value::Array(items)) = table.get(key)
                {
                    location = items
                        .iter()
                        .position(|t| t.get("name").and_then(|n| n.as_str()) == Some(head))
                        .map(|i| (key, i));
                }
            }
            let found = location.and_then(|(key, i)| {
                table
                    .get_mut(key)
                    .and_then(|v| v.as_array_mut())
                    .and_then(|a| a.get_mut(i))
                    .and_then(|v| v.as_table_mut())
            });
            found.ok_or_else(|| {
                SceneError(format!(
                    "--set {path}: must start with camera, integrator, environment or a shape or light name ({}), got {head}",
                    names.join(", ")
                ))
            })?
        }
    };
    let mut t = target;
    for seg in &segments[1..segments.len() - 1] {
        t = t
            .entry(*seg)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| SceneError(format!("--set {path}: {seg} is not a table")))?;
    }
    t.insert(segments[segments.len() - 1].to_string(), value);
    Ok(())
}

fn object_names(table: &toml::Table) -> Vec<String> {
    let mut names = Vec::new();
    for key in ["shape", "light"] {
        if let Some(toml::Value::Array(items)) = table.get(key) {
            for item in items {
                if let Some(n) = item.get("name").and_then(|n| n.as_str()) {
                    names.push(n.to_string());
                }
            }
        }
    }
    names
}

#[cfg(test)]
mod tests {
    use super::super::testing::{SHADOW, load};
    use super::*;
    use crate::tracer::material::Bsdf;
    use crate::tracer::shape::Shape;
    use glam::DVec3;

    #[test]
    fn overrides_address_shapes_by_name() {
        let s = load(
            SHADOW,
            &[
                "light.radius=0.05",
                "camera.width=64",
                "blocker.material.albedo=0.25",
                "light.center=0,0,2",
            ],
        )
        .unwrap();
        assert_eq!(s.camera.width, 64);
        assert_eq!(
            s.objects[2].shape,
            Shape::disk(DVec3::new(0.0, 0.0, 2.0), -DVec3::Z, 0.05, false).unwrap()
        );
        assert_eq!(s.objects[1].material.bsdf, Bsdf::Diffuse { albedo: 0.25 });
    }

    #[test]
    fn value_parsing() {
        assert_eq!(parse_value("64"), toml::Value::Integer(64));
        assert_eq!(parse_value("0.05"), toml::Value::Float(0.05));
        assert_eq!(
            parse_value("0,0,3"),
            toml::Value::Array(vec![0.0.into(), 0.0.into(), 3.0.into()])
        );
        assert_eq!(parse_value("sky"), toml::Value::String("sky".into()));
    }
}
