//! Topic descriptions and their protobuf schemas (`FileDescriptorSet`, built at run time).
//!
//! The descriptor messages (`google/protobuf/descriptor.proto`: `FileDescriptorSet`,
//! `FileDescriptorProto`, `DescriptorProto`, `FieldDescriptorProto`, `SourceCodeInfo`) are the
//! typed ones of `prost-types`, encoded and decoded by prost: prost checks every length against
//! the bytes left and bounds the nesting (100 levels), and the reader bounds the bytes it gives
//! it ([`crate::ReadLimits::max_schema_bytes`]).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::source_code_info::Location;
use prost_types::{
    DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet, SourceCodeInfo,
};

/// The shape of one field of a topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FieldShape {
    /// One number per message (`double`, or `float` at [`crate::Precision::F32`]).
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

fn inconsistent(field: String, reason: String) -> Error {
    Error::Invalid { field, reason }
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

/// The `FileDescriptorSet` of `topic`'s message (proto3, one file, field numbers in order,
/// units and descriptions as leading comments). `float` fields when `f32`.
pub(crate) fn descriptor_set(topic: &TopicSpec, f32: bool) -> FileDescriptorSet {
    let (package, name) = match topic.message.rsplit_once('.') {
        Some((p, n)) => (Some(p.to_string()), n),
        None => (None, topic.message.as_str()),
    };
    let ty = if f32 { Type::Float } else { Type::Double };
    let mut fields = Vec::with_capacity(topic.fields.len());
    let mut locations = Vec::new();
    for (j, f) in topic.fields.iter().enumerate() {
        // `validate` bounds the fields to 100 000, so the numbers fit an i32.
        let j = i32::try_from(j).unwrap_or(i32::MAX);
        let label = match f.shape {
            FieldShape::Scalar => Label::Optional,
            FieldShape::Vector(_) => Label::Repeated,
        };
        fields.push(FieldDescriptorProto {
            name: Some(f.name.clone()),
            number: Some(j + 1),
            label: Some(label as i32),
            r#type: Some(ty as i32),
            ..Default::default()
        });
        let comment = match (f.unit.is_empty(), f.description.is_empty()) {
            (true, true) => continue,
            (true, false) => format!(" {}\n", f.description),
            (false, true) => format!(" [{}]\n", f.unit),
            (false, false) => format!(" {} [{}]\n", f.description, f.unit),
        };
        // path: FileDescriptorProto.message_type (4), message 0, DescriptorProto.field (2),
        // field j; span: line j (no source file: a nominal position).
        locations.push(Location {
            path: vec![4, 0, 2, j],
            span: vec![j, 0, 0],
            leading_comments: Some(comment),
            ..Default::default()
        });
    }
    let file = FileDescriptorProto {
        name: Some(format!("{}.proto", topic.message.replace('.', "/"))),
        package,
        message_type: vec![DescriptorProto {
            name: Some(name.to_string()),
            field: fields,
            ..Default::default()
        }],
        source_code_info: (!locations.is_empty()).then_some(SourceCodeInfo {
            location: locations,
        }),
        syntax: Some("proto3".into()),
        ..Default::default()
    };
    FileDescriptorSet { file: vec![file] }
}

/// [`descriptor_set`] serialized: the MCAP schema data of `topic`.
pub(crate) fn file_descriptor_set(topic: &TopicSpec, f32: bool) -> Vec<u8> {
    descriptor_set(topic, f32).encode_to_vec()
}

/// One field of a message type read from a `FileDescriptorSet`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct DescribedField {
    /// Field name.
    pub name: String,
    /// Field number.
    pub number: u32,
    /// Its type.
    pub ty: Type,
    /// `LABEL_REPEATED`.
    pub repeated: bool,
}

/// Looks for message `full` (`pkg.Outer.Inner`) among `messages`, whose full names are
/// `prefix.name`.
fn search<'a>(
    messages: &'a [DescriptorProto],
    prefix: &str,
    full: &str,
) -> Option<&'a DescriptorProto> {
    messages.iter().find_map(|m| {
        let name = m.name();
        let this = if prefix.is_empty() {
            name.to_string()
        } else {
            format!("{prefix}.{name}")
        };
        if this == full {
            Some(m)
        } else if full.starts_with(&this) {
            search(&m.nested_type, &this, full)
        } else {
            None
        }
    })
}

/// The fields of message `full_name` in the serialized `FileDescriptorSet` `set`. Fields of an
/// unknown type (a newer `descriptor.proto`) are left out, like strings and messages later.
pub(crate) fn find_message(
    set: &[u8],
    full_name: &str,
) -> std::result::Result<Vec<DescribedField>, String> {
    let full = full_name.strip_prefix('.').unwrap_or(full_name);
    let set = FileDescriptorSet::decode(set)
        .map_err(|e| format!("not a valid google.protobuf.FileDescriptorSet: {e}"))?;
    let message = set
        .file
        .iter()
        .find_map(|f| search(&f.message_type, f.package(), full))
        .ok_or_else(|| format!("message type `{full}` is not in its FileDescriptorSet"))?;
    let mut out = Vec::with_capacity(message.field.len());
    for f in &message.field {
        let number = f
            .number
            .and_then(|n| u32::try_from(n).ok())
            .filter(|n| (1..=536_870_911).contains(n))
            .ok_or_else(|| format!("field `{}` has an invalid number", f.name()))?;
        let Ok(ty) = Type::try_from(f.r#type.unwrap_or(0)) else {
            continue;
        };
        out.push(DescribedField {
            name: f.name().to_string(),
            number,
            ty,
            repeated: f.label() == Label::Repeated,
        });
    }
    Ok(out)
}
