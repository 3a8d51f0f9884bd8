//! Reading YAML: every file of every kind goes through [`parse_yaml`], which refuses a
//! number that is not finite (`.nan`, `.inf`, or a literal too large for f64 such as
//! `1e400`) wherever it appears, with its line and column, before the typed parse; and
//! [`FileKind`] tells which kind of redarm file a document is, so that a scene given
//! where a design is expected is named as such.

use std::collections::BTreeSet;
use std::fmt;
use std::path::Path;

use serde::Deserialize;
use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde_saphyr::Spanned;

use super::error::{Location, SpecError};

/// The kinds of YAML file redarm reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// An arm: `planar:` or `spatial:` with `joints:`, or `urdf:`.
    Design,
    /// Obstacles: `planar:` or `spatial:` as a list.
    Scene,
    /// A design study: `base:` and `parameters:`.
    Study,
    /// A task path: `segments:`.
    Path,
}

impl FileKind {
    pub fn name(&self) -> &'static str {
        match self {
            FileKind::Design => "a design file (an arm)",
            FileKind::Scene => "a scene file (obstacles)",
            FileKind::Study => "a study file",
            FileKind::Path => "a path file (a task path)",
        }
    }
}

/// A YAML node as far as the scan needs it: numbers with where they are.
enum Node {
    Number(f64),
    Seq(Vec<Spanned<Node>>),
    Map(Vec<(String, Spanned<Node>)>),
    Other,
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Node;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any YAML value")
            }
            fn visit_f64<E>(self, v: f64) -> Result<Node, E> {
                Ok(Node::Number(v))
            }
            fn visit_f32<E>(self, v: f32) -> Result<Node, E> {
                Ok(Node::Number(v.into()))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Node, E> {
                Ok(Node::Number(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Node, E> {
                Ok(Node::Number(v as f64))
            }
            fn visit_i128<E>(self, _: i128) -> Result<Node, E> {
                Ok(Node::Other)
            }
            fn visit_u128<E>(self, _: u128) -> Result<Node, E> {
                Ok(Node::Other)
            }
            fn visit_bool<E>(self, _: bool) -> Result<Node, E> {
                Ok(Node::Other)
            }
            fn visit_str<E>(self, _: &str) -> Result<Node, E> {
                Ok(Node::Other)
            }
            fn visit_string<E>(self, _: String) -> Result<Node, E> {
                Ok(Node::Other)
            }
            fn visit_bytes<E>(self, _: &[u8]) -> Result<Node, E> {
                Ok(Node::Other)
            }
            fn visit_unit<E>(self) -> Result<Node, E> {
                Ok(Node::Other)
            }
            fn visit_none<E>(self) -> Result<Node, E> {
                Ok(Node::Other)
            }
            fn visit_some<D: de::Deserializer<'de>>(self, d: D) -> Result<Node, D::Error> {
                Node::deserialize(d)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element::<Spanned<Node>>()? {
                    out.push(v);
                }
                Ok(Node::Seq(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
                let mut out = Vec::new();
                while let Some(k) = map.next_key::<Key>()? {
                    out.push((k.0, map.next_value::<Spanned<Node>>()?));
                }
                Ok(Node::Map(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// A mapping key as text (non-string keys are kept as an empty name).
struct Key(String);

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Key;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a key")
            }
            fn visit_str<E>(self, v: &str) -> Result<Key, E> {
                Ok(Key(v.to_string()))
            }
            fn visit_bool<E>(self, v: bool) -> Result<Key, E> {
                Ok(Key(v.to_string()))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Key, E> {
                Ok(Key(v.to_string()))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Key, E> {
                Ok(Key(v.to_string()))
            }
            fn visit_f64<E>(self, v: f64) -> Result<Key, E> {
                Ok(Key(v.to_string()))
            }
            fn visit_unit<E>(self) -> Result<Key, E> {
                Ok(Key(String::new()))
            }
        }
        match d.deserialize_any(V) {
            Ok(k) => Ok(k),
            Err(_) => Ok(Key(String::new())),
        }
    }
}

fn options() -> serde_saphyr::Options {
    serde_saphyr::options! { with_snippet: false }
}

/// The scan sees every number, NaN and infinities included.
fn scan_options() -> serde_saphyr::Options {
    serde_saphyr::options! {
        with_snippet: false,
        non_finite_float_policy: serde_saphyr::NonFiniteFloatPolicy::PassThrough,
    }
}

fn yaml_error(path: &Path, e: &serde_saphyr::Error) -> SpecError {
    let location = e
        .location()
        .map_or_else(|| Location::start(path), |l| Location::from_yaml(path, &l));
    SpecError::invalid(location, first_line_without_location(&e.to_string()))
}

/// The first non-finite number in the tree, with its location and key path.
fn non_finite(node: &Spanned<Node>, key: &str) -> Option<(serde_saphyr::Location, String, f64)> {
    match &node.value {
        Node::Number(x) if !x.is_finite() => Some((node.referenced, key.to_string(), *x)),
        Node::Seq(items) => items.iter().find_map(|n| non_finite(n, key)),
        Node::Map(entries) => entries.iter().find_map(|(k, n)| non_finite(n, k)),
        _ => None,
    }
}

/// The byte ranges of every numeric scalar in a YAML text, in document order (for
/// fuzzing and tests that put other numbers in their place).
pub fn number_literals(text: &str) -> Vec<(usize, usize)> {
    fn walk(n: &Spanned<Node>, out: &mut Vec<(usize, usize)>) {
        match &n.value {
            Node::Number(_) => {
                let s = n.referenced.span();
                if let (Some(o), Some(l)) = (s.byte_offset(), s.byte_len()) {
                    out.push((o as usize, (o + l) as usize));
                }
            }
            Node::Seq(items) => items.iter().for_each(|i| walk(i, out)),
            Node::Map(entries) => entries.iter().for_each(|(_, v)| walk(v, out)),
            Node::Other => {}
        }
    }
    let mut out = Vec::new();
    if let Ok(tree) = serde_saphyr::from_str_with_options::<Spanned<Node>>(text, scan_options()) {
        walk(&tree, &mut out);
    }
    out.sort_unstable();
    out
}

/// Parse a YAML document into `T`, refusing non-finite numbers first.
pub fn parse_yaml<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T, SpecError> {
    // The scan only fails where the typed parse would fail too; let that one speak.
    if let Ok(tree) = serde_saphyr::from_str_with_options::<Spanned<Node>>(text, scan_options())
        && let Some((at, key, x)) = non_finite(&tree, "")
    {
        let what = if x.is_nan() {
            "NaN"
        } else {
            "an infinite number"
        };
        let field = if key.is_empty() {
            String::new()
        } else {
            format!(" in `{key}`")
        };
        return Err(SpecError::invalid(
            Location::from_yaml(path, &at),
            format!(
                "expected a finite number{field}, found {what} (a literal beyond 1.8e308 also reads as infinite)"
            ),
        ));
    }
    serde_saphyr::from_str_with_options::<T>(text, options()).map_err(|e| yaml_error(path, &e))
}

/// The kind of redarm file a YAML document is, from its top-level keys (None when it is
/// not a mapping or has none of the telling keys).
pub fn kind_of(text: &str) -> Option<FileKind> {
    let tree = serde_saphyr::from_str_with_options::<Spanned<Node>>(text, scan_options()).ok()?;
    let Node::Map(entries) = &tree.value else {
        return None;
    };
    let keys: BTreeSet<&str> = entries.iter().map(|(k, _)| k.as_str()).collect();
    if keys.contains("base") && keys.contains("parameters") {
        return Some(FileKind::Study);
    }
    if keys.contains("segments") {
        return Some(FileKind::Path);
    }
    if keys.contains("urdf") {
        return Some(FileKind::Design);
    }
    for (k, v) in entries {
        if k == "planar" || k == "spatial" {
            return Some(match v.value {
                Node::Seq(_) => FileKind::Scene,
                _ => FileKind::Design,
            });
        }
    }
    None
}

/// Refuse a file of another kind than `expected`, naming what it is and where it goes.
pub fn expect_kind(path: &Path, text: &str, expected: FileKind) -> Result<(), SpecError> {
    match kind_of(text) {
        Some(k) if k != expected => Err(SpecError::WrongKind {
            location: Location::start(path),
            found: k,
            expected,
        }),
        _ => Ok(()),
    }
}

/// serde-saphyr's messages may repeat the position; keep the message itself.
fn first_line_without_location(message: &str) -> String {
    let line = message.lines().next().unwrap_or(message).trim();
    match line.rfind(" at line ") {
        Some(i) => line[..i].to_string(),
        None => line.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize)]
    #[allow(dead_code)]
    struct T {
        a: f64,
        b: Vec<f64>,
    }

    #[test]
    fn non_finite_numbers_are_refused_where_they_are() {
        let p = Path::new("t.yaml");
        assert!(parse_yaml::<T>(p, "a: 1.0\nb: [1, 2.5]\n").is_ok());
        for (text, line, col) in [
            ("a: .nan\nb: []\n", 1, 4),
            ("a: 1\nb: [0, .inf]\n", 2, 8),
            ("a: 1e400\nb: []\n", 1, 4),
        ] {
            let e = parse_yaml::<T>(p, text).unwrap_err();
            let l = e.location().unwrap();
            assert_eq!((l.line, l.column), (line, col), "{text}: {e}");
            assert!(e.message().contains("finite"), "{e}");
        }
    }

    #[test]
    fn number_literals_are_the_numeric_scalars() {
        let t = "name: a-3r\ndescription: >-\n  a 0.8 m arm\nj: { length: 1.5, lower: -170 }\nx: [1e-3, 2]\n";
        let found: Vec<&str> = number_literals(t).iter().map(|&(a, b)| &t[a..b]).collect();
        assert_eq!(found, ["1.5", "-170", "1e-3", "2"]);
    }

    #[test]
    fn file_kinds_are_told_apart() {
        assert_eq!(kind_of("planar:\n  joints: []\n"), Some(FileKind::Design));
        assert_eq!(kind_of("planar:\n  - { name: w }\n"), Some(FileKind::Scene));
        assert_eq!(
            kind_of("base: x.yaml\nparameters: []\n"),
            Some(FileKind::Study)
        );
        assert_eq!(kind_of("segments: []\n"), Some(FileKind::Path));
        assert_eq!(kind_of("- 1\n"), None);
        let e = expect_kind(Path::new("s.yaml"), "planar: []\n", FileKind::Design).unwrap_err();
        assert!(e.message().contains("scene file"), "{e}");
    }
}
