//! Scenario keys by dotted path (`model.load_kg`, `reference.duration_s`, `suit.flexor_arm_offset_m[1]`,
//! `reference[1].end_rad`): how studies and sweeps override one key of a scenario. A path is a
//! list of table keys, each optionally followed by `[i]` (an array item, 0-based). Setting a key
//! creates the tables on the way (a section the base scenario leaves out); an index must exist.

use toml::{Table, Value};

/// Why a key path could not be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    /// The path is not `name(.name|[i])*`.
    #[error("key `{path}`: expected a dotted path such as `model.load_kg` or `suit.flexor_arm_offset_m[1]`")]
    Syntax {
        /// The path.
        path: String,
    },
    /// The path goes through a value that is not a table or an array.
    #[error("key `{path}`: `{at}` is {found}, not a table or an array")]
    NotContainer {
        /// The path.
        path: String,
        /// The prefix that is not a container.
        at: String,
        /// What it is.
        found: &'static str,
    },
    /// An array index past the end.
    #[error("key `{path}`: `{at}` has {len} items, so index {index} does not exist")]
    Index {
        /// The path.
        path: String,
        /// The array's path.
        at: String,
        /// Its length.
        len: usize,
        /// The index asked for.
        index: usize,
    },
}

#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

fn parse(path: &str) -> Result<Vec<Segment>, KeyError> {
    let bad = || KeyError::Syntax { path: path.to_string() };
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(bad());
        }
        out.push(Segment::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(bad)?;
            if !rest.starts_with('[') {
                return Err(bad());
            }
            let index: usize = rest[1..close].parse().map_err(|_| bad())?;
            out.push(Segment::Index(index));
            rest = &rest[close + 1..];
        }
    }
    Ok(out)
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

fn prefix(segs: &[Segment]) -> String {
    let mut s = String::new();
    for seg in segs {
        match seg {
            Segment::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Segment::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Sets the key at `path` of `root` to `value`, creating missing tables on the way.
pub fn set_key(root: &mut Table, path: &str, value: Value) -> Result<(), KeyError> {
    let segs = parse(path)?;
    let Some(Segment::Key(first)) = segs.first() else {
        return Err(KeyError::Syntax { path: path.to_string() });
    };
    if segs.len() == 1 {
        root.insert(first.clone(), value);
        return Ok(());
    }
    let next = root.entry(first.clone()).or_insert_with(|| empty_for(&segs[1]));
    set_in(next, &segs, 1, path, value)
}

fn empty_for(next: &Segment) -> Value {
    match next {
        Segment::Key(_) => Value::Table(Table::new()),
        Segment::Index(_) => Value::Array(Vec::new()),
    }
}

fn set_in(cur: &mut Value, segs: &[Segment], i: usize, path: &str, value: Value) -> Result<(), KeyError> {
    if i == segs.len() {
        *cur = value;
        return Ok(());
    }
    match (&segs[i], cur) {
        (Segment::Key(k), Value::Table(t)) => {
            let last = i + 1 == segs.len();
            if last {
                t.insert(k.clone(), value);
                return Ok(());
            }
            let next = t.entry(k.clone()).or_insert_with(|| empty_for(&segs[i + 1]));
            set_in(next, segs, i + 1, path, value)
        }
        (Segment::Index(n), Value::Array(a)) => {
            let len = a.len();
            let item = a.get_mut(*n).ok_or_else(|| KeyError::Index {
                path: path.to_string(),
                at: prefix(&segs[..i]),
                len,
                index: *n,
            })?;
            set_in(item, segs, i + 1, path, value)
        }
        // a single table indexed as [0] (a one-item list written as a table, e.g. `[reference]`)
        (Segment::Index(0), v @ Value::Table(_)) => set_in(v, segs, i + 1, path, value),
        (_, v) => Err(KeyError::NotContainer { path: path.to_string(), at: prefix(&segs[..i]), found: type_name(v) }),
    }
}

/// The value at `path` of `root`, if present.
pub fn get_key<'a>(root: &'a Table, path: &str) -> Result<Option<&'a Value>, KeyError> {
    let segs = parse(path)?;
    let mut cur: Option<&Value> = None;
    for (i, seg) in segs.iter().enumerate() {
        let next = match (seg, cur) {
            (Segment::Key(k), None) => root.get(k),
            (Segment::Key(k), Some(Value::Table(t))) => t.get(k),
            (Segment::Index(n), Some(Value::Array(a))) => a.get(*n),
            (Segment::Index(0), Some(v @ Value::Table(_))) => Some(v),
            (_, Some(v)) => {
                return Err(KeyError::NotContainer {
                    path: path.to_string(),
                    at: prefix(&segs[..i]),
                    found: type_name(v),
                });
            }
            (Segment::Index(_), None) => return Err(KeyError::Syntax { path: path.to_string() }),
        };
        match next {
            Some(v) => cur = Some(v),
            None => return Ok(None),
        }
    }
    Ok(cur)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_and_get() {
        let mut t: Table = toml::from_str("[model]\nload_kg = 1.0\n[reference]\nduration_s = 1.0\n").unwrap();
        set_key(&mut t, "model.load_kg", Value::Float(5.0)).unwrap();
        set_key(&mut t, "suit.enabled", Value::Boolean(false)).unwrap();
        set_key(&mut t, "reference[0].duration_s", Value::Float(2.0)).unwrap();
        assert_eq!(get_key(&t, "model.load_kg").unwrap(), Some(&Value::Float(5.0)));
        assert_eq!(get_key(&t, "suit.enabled").unwrap(), Some(&Value::Boolean(false)));
        assert_eq!(get_key(&t, "reference.duration_s").unwrap(), Some(&Value::Float(2.0)));
        let mut t: Table = toml::from_str("[suit]\nflexor_arm_offset_m = [0.04, 0.14, 0.0]\n").unwrap();
        set_key(&mut t, "suit.flexor_arm_offset_m[1]", Value::Float(0.2)).unwrap();
        assert_eq!(get_key(&t, "suit.flexor_arm_offset_m[1]").unwrap(), Some(&Value::Float(0.2)));
        let e = set_key(&mut t, "suit.flexor_arm_offset_m[3]", Value::Float(0.2)).unwrap_err();
        assert!(e.to_string().contains("has 3 items"), "{e}");
        assert!(set_key(&mut t, "a..b", Value::Float(0.0)).is_err());
        assert!(set_key(&mut t, "suit.flexor_arm_offset_m[1].x", Value::Float(0.0)).is_err());
    }
}
