//! A scenario field set by its dotted path (`controller.beta_min_deg`, `task.max_speed_mps`,
//! `faults.0.probability`) in the scenario's TOML before the scenario is read, so that the
//! scenario's own checks judge the result and name what is wrong.

use toml::{Table, Value};

/// Set `path` to `value` in `doc`, creating tables on the way; a number in the path indexes an
/// array that must already hold that element.
pub fn set(doc: &mut Table, path: &str, value: Value) -> Result<(), String> {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!(
            "`{path}` is not a dotted field path such as `task.max_speed_mps`"
        ));
    }
    in_table(doc, &parts, value, path)
}

fn in_table(t: &mut Table, parts: &[&str], value: Value, path: &str) -> Result<(), String> {
    let (key, rest) = parts.split_first().expect("a path has a part");
    if rest.is_empty() {
        t.insert((*key).to_string(), value);
        return Ok(());
    }
    let entry = t
        .entry((*key).to_string())
        .or_insert_with(|| Value::Table(Table::new()));
    in_value(entry, rest, value, path)
}

fn in_value(v: &mut Value, parts: &[&str], value: Value, path: &str) -> Result<(), String> {
    match v {
        Value::Table(t) => in_table(t, parts, value, path),
        Value::Array(a) => {
            let (part, rest) = parts.split_first().expect("a path has a part");
            let len = a.len();
            let i: usize = part.parse().map_err(|_| {
                format!("`{path}`: `{part}` indexes a list, so it must be a number")
            })?;
            let slot = a.get_mut(i).ok_or_else(|| {
                format!("`{path}`: the list has {len} entries, so there is no {i}")
            })?;
            if rest.is_empty() {
                *slot = value;
                Ok(())
            } else {
                in_value(slot, rest, value, path)
            }
        }
        _ => Err(format!(
            "`{path}` goes inside a field that is neither a table nor a list"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_set_created_and_indexed() {
        let mut doc: Table = toml::from_str(
            "name = \"a\"\n[task]\nkind = \"hold\"\n[[faults]]\nkind = \"estop\"\nat_s = 1.0\n",
        )
        .unwrap();
        set(&mut doc, "task.max_speed_mps", Value::Float(0.1)).unwrap();
        set(&mut doc, "controller.beta_min_deg", Value::Float(5.0)).unwrap();
        set(&mut doc, "faults.0.at_s", Value::Float(2.0)).unwrap();
        assert_eq!(doc["task"]["max_speed_mps"].as_float(), Some(0.1));
        assert_eq!(doc["controller"]["beta_min_deg"].as_float(), Some(5.0));
        assert_eq!(doc["faults"][0]["at_s"].as_float(), Some(2.0));
        assert!(
            set(&mut doc, "faults.3.at_s", Value::Float(2.0))
                .unwrap_err()
                .contains("no 3")
        );
        assert!(set(&mut doc, "faults.x.at_s", Value::Float(2.0)).is_err());
        assert!(set(&mut doc, "name.x", Value::Float(2.0)).is_err());
        assert!(set(&mut doc, "task..x", Value::Float(2.0)).is_err());
        // The document survives a failed set.
        assert_eq!(doc["name"].as_str(), Some("a"));
    }
}
