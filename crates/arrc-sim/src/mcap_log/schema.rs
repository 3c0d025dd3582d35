//! Topic descriptions and their protobuf schemas (`FileDescriptorSet`, built at run time).
//!
//! The descriptor messages (`google/protobuf/descriptor.proto`: `FileDescriptorSet`,
//! `FileDescriptorProto`, `DescriptorProto`, `FieldDescriptorProto`, `SourceCodeInfo`) are
//! written and read with the small wire helpers of [`super::wire`] rather than `prost-types`:
//! only a dozen of their fields are needed, and the reader then uses the same bounded decoder
//! for schemas as for messages.

use serde::{Deserialize, Serialize};

use super::wire::{self, Value};
use crate::error::{Result, SimError};

/// The shape of one field of a topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FieldShape {
    /// One number per message (`double`, or `float` at [`super::Precision::F32`]).
    Scalar,
    /// A fixed number of values per message: a packed `repeated double` (or `float`) of this
    /// length (0 allowed: the field is then never written).
    Vector(usize),
}

impl FieldShape {
    /// Values per message: 1 for a scalar, `n` for `Vector(n)`.
    pub fn width(self) -> usize {
        match self {
            FieldShape::Scalar => 1,
            FieldShape::Vector(n) => n,
        }
    }
}

/// One field of a topic's message.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FieldSpec {
    /// Field name: a protobuf identifier (`[A-Za-z_][A-Za-z0-9_]*`), unique in its topic.
    pub name: String,
    /// Unit (`m`, `V`, `m/s`; empty when dimensionless): written in the schema's comments.
    pub unit: String,
    /// One-line description: written in the schema's comments.
    pub description: String,
    /// Scalar or fixed-length vector.
    pub shape: FieldShape,
}

/// One topic (channel) of a log and its message type.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TopicSpec {
    /// Topic name (`/loop`): non-empty, unique in the log.
    pub topic: String,
    /// Full protobuf message name (`arrc.Loop`): dot-separated identifiers; everything
    /// before the last dot is the package. Also the MCAP schema name.
    pub message: String,
    /// The fields, in order: field numbers are 1, 2, 3, ... in this order.
    pub fields: Vec<FieldSpec>,
}

impl TopicSpec {
    /// Values per message: the sum of the fields' widths.
    pub fn width(&self) -> usize {
        self.fields.iter().map(|f| f.shape.width()).sum()
    }
}

fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn inconsistent(field: String, reason: String) -> SimError {
    SimError::Inconsistent { field, reason }
}

/// Checks names and uniqueness of `topics` (see [`TopicSpec`], [`FieldSpec`]).
pub(crate) fn validate(topics: &[TopicSpec]) -> Result<()> {
    if topics.len() > usize::from(u16::MAX) {
        return Err(inconsistent(
            "topics".into(),
            format!("at most 65535 topics, got {}", topics.len()),
        ));
    }
    for (i, t) in topics.iter().enumerate() {
        if t.topic.is_empty() {
            return Err(inconsistent(
                format!("topics[{i}].topic"),
                "must not be empty".into(),
            ));
        }
        if topics.iter().take(i).any(|o| o.topic == t.topic) {
            return Err(inconsistent(
                format!("topics[{i}].topic"),
                format!("topic `{}` is given twice", t.topic),
            ));
        }
        if t.message.is_empty() || !t.message.split('.').all(is_identifier) {
            return Err(inconsistent(
                format!("topics[{i}].message"),
                format!(
                    "must be dot-separated identifiers like `arrc.Loop`, got `{}`",
                    t.message
                ),
            ));
        }
        if t.fields.len() > 100_000 {
            return Err(inconsistent(
                format!("topics[{i}].fields"),
                format!("at most 100000 fields, got {}", t.fields.len()),
            ));
        }
        for (j, f) in t.fields.iter().enumerate() {
            if !is_identifier(&f.name) {
                return Err(inconsistent(
                    format!("topics[{i}].fields[{j}].name"),
                    format!(
                        "must be an identifier ([A-Za-z_][A-Za-z0-9_]*), got `{}`",
                        f.name
                    ),
                ));
            }
            if t.fields.iter().take(j).any(|o| o.name == f.name) {
                return Err(inconsistent(
                    format!("topics[{i}].fields[{j}].name"),
                    format!("field `{}` is given twice in topic `{}`", f.name, t.topic),
                ));
            }
            if f.shape.width() > (1 << 24) {
                return Err(inconsistent(
                    format!("topics[{i}].fields[{j}].shape"),
                    format!(
                        "a vector has at most 16777216 values, got {}",
                        f.shape.width()
                    ),
                ));
            }
        }
    }
    Ok(())
}

// descriptor.proto enum values.
const LABEL_OPTIONAL: u64 = 1;
const LABEL_REPEATED: u64 = 3;
pub(crate) const TYPE_DOUBLE: u32 = 1;
pub(crate) const TYPE_FLOAT: u32 = 2;

/// The serialized `FileDescriptorSet` of `topic`'s message (proto3, one file, field numbers in
/// order, units and descriptions as leading comments). `float` fields when `f32`.
pub(crate) fn file_descriptor_set(topic: &TopicSpec, f32: bool) -> Vec<u8> {
    let (package, name) = match topic.message.rsplit_once('.') {
        Some((p, n)) => (p, n),
        None => ("", topic.message.as_str()),
    };
    let ty = u64::from(if f32 { TYPE_FLOAT } else { TYPE_DOUBLE });
    let mut message = Vec::new();
    wire::put_bytes(&mut message, 1, name.as_bytes());
    let mut source_info = Vec::new();
    for (j, f) in topic.fields.iter().enumerate() {
        let mut field = Vec::new();
        wire::put_bytes(&mut field, 1, f.name.as_bytes());
        wire::put_varint_field(&mut field, 3, j as u64 + 1);
        let label = match f.shape {
            FieldShape::Scalar => LABEL_OPTIONAL,
            FieldShape::Vector(_) => LABEL_REPEATED,
        };
        wire::put_varint_field(&mut field, 4, label);
        wire::put_varint_field(&mut field, 5, ty);
        wire::put_bytes(&mut message, 2, &field);
        // SourceCodeInfo.Location {path: [4 (message_type), 0, 2 (field), j], span, comment}.
        let comment = match (f.unit.is_empty(), f.description.is_empty()) {
            (true, true) => continue,
            (true, false) => format!(" {}\n", f.description),
            (false, true) => format!(" [{}]\n", f.unit),
            (false, false) => format!(" {} [{}]\n", f.description, f.unit),
        };
        let mut path = Vec::new();
        for p in [4, 0, 2, j as u64] {
            wire::put_varint(&mut path, p);
        }
        let mut span = Vec::new();
        for s in [j as u64, 0, 0] {
            wire::put_varint(&mut span, s);
        }
        let mut location = Vec::new();
        wire::put_bytes(&mut location, 1, &path);
        wire::put_bytes(&mut location, 2, &span);
        wire::put_bytes(&mut location, 3, comment.as_bytes());
        wire::put_bytes(&mut source_info, 1, &location);
    }
    let mut file = Vec::new();
    let file_name = format!("{}.proto", topic.message.replace('.', "/"));
    wire::put_bytes(&mut file, 1, file_name.as_bytes());
    if !package.is_empty() {
        wire::put_bytes(&mut file, 2, package.as_bytes());
    }
    wire::put_bytes(&mut file, 4, &message);
    if !source_info.is_empty() {
        wire::put_bytes(&mut file, 9, &source_info);
    }
    wire::put_bytes(&mut file, 12, b"proto3");
    let mut set = Vec::new();
    wire::put_bytes(&mut set, 1, &file);
    set
}

/// One field of a message type read from a `FileDescriptorSet`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct DescribedField {
    /// Field name.
    pub name: String,
    /// Field number.
    pub number: u32,
    /// `FieldDescriptorProto.Type` (1 double, 2 float, ...).
    pub ty: u32,
    /// `LABEL_REPEATED`.
    pub repeated: bool,
}

fn utf8(b: &[u8], what: &str) -> std::result::Result<String, String> {
    String::from_utf8(b.to_vec()).map_err(|_| format!("{what} is not UTF-8"))
}

fn parse_fields(message: &[u8]) -> std::result::Result<Vec<DescribedField>, String> {
    let mut out = Vec::new();
    let mut r = wire::Reader::new(message);
    while let Some((n, v)) = r.field()? {
        let (2, Value::Bytes(field)) = (n, v) else {
            continue;
        };
        let mut f = DescribedField {
            name: String::new(),
            number: 0,
            ty: 0,
            repeated: false,
        };
        let mut fr = wire::Reader::new(field);
        while let Some((n, v)) = fr.field()? {
            match (n, v) {
                (1, Value::Bytes(b)) => f.name = utf8(b, "a field name")?,
                (3, Value::Varint(x)) => f.number = u32::try_from(x).unwrap_or(0),
                (4, Value::Varint(x)) => f.repeated = x == LABEL_REPEATED,
                (5, Value::Varint(x)) => f.ty = u32::try_from(x).unwrap_or(0),
                _ => {}
            }
        }
        if f.number == 0 || f.number > 536_870_911 {
            return Err(format!("field `{}` has an invalid number", f.name));
        }
        out.push(f);
    }
    Ok(out)
}

/// Looks for message `full` (`pkg.Outer.Inner`) in `DescriptorProto` bytes `message` whose
/// full name is `prefix.name`; `depth` bounds the nesting.
fn search_message(
    message: &[u8],
    prefix: &str,
    full: &str,
    depth: u32,
) -> std::result::Result<Option<Vec<DescribedField>>, String> {
    if depth > 64 {
        return Err("message types nested more than 64 deep".into());
    }
    let mut name = None;
    let mut r = wire::Reader::new(message);
    while let Some((n, v)) = r.field()? {
        if let (1, Value::Bytes(b)) = (n, v) {
            name = Some(utf8(b, "a message name")?);
        }
    }
    let name = name.unwrap_or_default();
    let this = if prefix.is_empty() {
        name
    } else {
        format!("{prefix}.{name}")
    };
    if this == full {
        return parse_fields(message).map(Some);
    }
    if !full.starts_with(&this) {
        return Ok(None);
    }
    let mut r = wire::Reader::new(message);
    while let Some((n, v)) = r.field()? {
        if let (3, Value::Bytes(nested)) = (n, v) {
            if let Some(found) = search_message(nested, &this, full, depth + 1)? {
                return Ok(Some(found));
            }
        }
    }
    Ok(None)
}

/// The fields of message `full_name` in the serialized `FileDescriptorSet` `set`.
pub(crate) fn find_message(
    set: &[u8],
    full_name: &str,
) -> std::result::Result<Vec<DescribedField>, String> {
    let full = full_name.strip_prefix('.').unwrap_or(full_name);
    let mut r = wire::Reader::new(set);
    while let Some((n, v)) = r.field()? {
        let (1, Value::Bytes(file)) = (n, v) else {
            continue;
        };
        let mut package = String::new();
        let mut fr = wire::Reader::new(file);
        while let Some((n, v)) = fr.field()? {
            if let (2, Value::Bytes(b)) = (n, v) {
                package = utf8(b, "a package name")?;
            }
        }
        let mut fr = wire::Reader::new(file);
        while let Some((n, v)) = fr.field()? {
            if let (4, Value::Bytes(message)) = (n, v) {
                if let Some(found) = search_message(message, &package, full, 0)? {
                    return Ok(found);
                }
            }
        }
    }
    Err(format!(
        "message type `{full}` is not in its FileDescriptorSet"
    ))
}
