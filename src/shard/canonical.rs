//! The canonical form of a run's description: the text a part's identity hashes.
//!
//! A run is identified by what it computes, not by how its files are written or how this
//! build prints its types. So the identity of a run is the hash of a canonical text of the
//! *parsed* description (the typed spec or scene, defaults filled in by the parser, scene
//! overrides applied), produced through `serde::Serialize`:
//!
//! - maps and structs: `{key:value,…}` with the entries sorted by the canonical text of
//!   their keys (field order in the source, or in a Rust struct, does not matter);
//! - `f64` as `f64:` and the 16 hex digits of its IEEE-754 bits, `f32` as `f32:` and 8
//!   (so `0.5` and `5e-1` are the same value, `-0.0` is not `0.0`, NaN and infinities keep
//!   their bits, and no decimal printing is involved);
//! - integers in decimal; strings JSON-quoted; `true`, `false`; `None` and `()` as `null`,
//!   `Some(x)` as `x`; sequences and tuples `[a,b,…]`; a unit enum variant as its quoted
//!   name, any other variant as `{"Name":value}`.
//!
//! The text starts with `mclab-canonical/` and [`CANONICAL_VERSION`]: a change to these
//! rules is a new version, never a silent change of every identity.
//!
//! # Example
//!
//! ```
//! use mclab::shard::canonical::text;
//! #[derive(serde::Serialize)]
//! struct Disk { radius: f64, center: [f64; 3] }
//! let a = text(&Disk { radius: 0.5, center: [0.0, 0.0, 1.0] }).unwrap();
//! assert_eq!(
//!     a,
//!     "mclab-canonical/1 {\"center\":[f64:0000000000000000,f64:0000000000000000,\
//!      f64:3ff0000000000000],\"radius\":f64:3fe0000000000000}"
//! );
//! ```

use serde::ser::{self, Serialize};
use std::fmt;

/// The version of the canonical rules above.
pub const CANONICAL_VERSION: u64 = 1;

/// A value that cannot be put in canonical form (a `Serialize` impl that reported an
/// error, or a map key that is itself a map).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CanonicalError(String);

impl fmt::Display for CanonicalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "no canonical form: {}", self.0)
    }
}

impl std::error::Error for CanonicalError {}

impl ser::Error for CanonicalError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        CanonicalError(msg.to_string())
    }
}

/// The canonical text of `value` (see the module doc), with its version prefix.
pub fn text<T: Serialize + ?Sized>(value: &T) -> Result<String, CanonicalError> {
    let mut out = format!("mclab-canonical/{CANONICAL_VERSION} ");
    out.push_str(&value.serialize(Canon)?);
    Ok(out)
}

/// The serializer: every value becomes its canonical text.
struct Canon;

/// A sequence or tuple being built.
struct Seq(Vec<String>);

/// A map or struct being built: its entries as (key text, value text).
struct Entries {
    entries: Vec<(String, String)>,
    key: Option<String>,
}

/// A variant with fields: its name around the fields' canonical text.
struct Variant<T> {
    name: &'static str,
    inner: T,
}

fn quote(s: &str) -> String {
    // JSON string syntax: quotes, backslashes and control characters escaped.
    serde_json::to_string(s).unwrap_or_else(|_| format!("{s:?}"))
}

impl Seq {
    fn close(self) -> String {
        format!("[{}]", self.0.join(","))
    }
}

impl Entries {
    fn new() -> Entries {
        Entries {
            entries: Vec::new(),
            key: None,
        }
    }

    fn close(mut self) -> String {
        self.entries.sort();
        let body: Vec<String> = self
            .entries
            .into_iter()
            .map(|(k, v)| format!("{k}:{v}"))
            .collect();
        format!("{{{}}}", body.join(","))
    }
}

fn tagged(name: &str, value: String) -> String {
    format!("{{{}:{value}}}", quote(name))
}

impl ser::Serializer for Canon {
    type Ok = String;
    type Error = CanonicalError;
    type SerializeSeq = Seq;
    type SerializeTuple = Seq;
    type SerializeTupleStruct = Seq;
    type SerializeTupleVariant = Variant<Seq>;
    type SerializeMap = Entries;
    type SerializeStruct = Entries;
    type SerializeStructVariant = Variant<Entries>;

    fn serialize_bool(self, v: bool) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_i8(self, v: i8) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_i16(self, v: i16) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_i32(self, v: i32) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_i64(self, v: i64) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_i128(self, v: i128) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_u8(self, v: u8) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_u16(self, v: u16) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_u32(self, v: u32) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_u64(self, v: u64) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_u128(self, v: u128) -> Result<String, CanonicalError> {
        Ok(v.to_string())
    }
    fn serialize_f32(self, v: f32) -> Result<String, CanonicalError> {
        Ok(format!("f32:{:08x}", v.to_bits()))
    }
    fn serialize_f64(self, v: f64) -> Result<String, CanonicalError> {
        Ok(format!("f64:{:016x}", v.to_bits()))
    }
    fn serialize_char(self, v: char) -> Result<String, CanonicalError> {
        Ok(quote(&v.to_string()))
    }
    fn serialize_str(self, v: &str) -> Result<String, CanonicalError> {
        Ok(quote(v))
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<String, CanonicalError> {
        let hex: String = v.iter().map(|b| format!("{b:02x}")).collect();
        Ok(format!("bytes:{hex}"))
    }
    fn serialize_none(self) -> Result<String, CanonicalError> {
        Ok("null".to_string())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<String, CanonicalError> {
        value.serialize(Canon)
    }
    fn serialize_unit(self) -> Result<String, CanonicalError> {
        Ok("null".to_string())
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<String, CanonicalError> {
        Ok("null".to_string())
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
    ) -> Result<String, CanonicalError> {
        Ok(quote(variant))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        value: &T,
    ) -> Result<String, CanonicalError> {
        value.serialize(Canon)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<String, CanonicalError> {
        Ok(tagged(variant, value.serialize(Canon)?))
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Seq, CanonicalError> {
        // The length hint comes from the value's own impl; capped, it only sizes a buffer.
        Ok(Seq(Vec::with_capacity(len.unwrap_or(0).min(1 << 16))))
    }
    fn serialize_tuple(self, len: usize) -> Result<Seq, CanonicalError> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(
        self,
        _name: &'static str,
        len: usize,
    ) -> Result<Seq, CanonicalError> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Variant<Seq>, CanonicalError> {
        Ok(Variant {
            name: variant,
            inner: self.serialize_seq(Some(len))?,
        })
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<Entries, CanonicalError> {
        Ok(Entries::new())
    }
    fn serialize_struct(self, _name: &'static str, _len: usize) -> Result<Entries, CanonicalError> {
        Ok(Entries::new())
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<Variant<Entries>, CanonicalError> {
        Ok(Variant {
            name: variant,
            inner: Entries::new(),
        })
    }
}

impl ser::SerializeSeq for Seq {
    type Ok = String;
    type Error = CanonicalError;
    fn serialize_element<T: Serialize + ?Sized>(
        &mut self,
        value: &T,
    ) -> Result<(), CanonicalError> {
        self.0.push(value.serialize(Canon)?);
        Ok(())
    }
    fn end(self) -> Result<String, CanonicalError> {
        Ok(self.close())
    }
}

impl ser::SerializeTuple for Seq {
    type Ok = String;
    type Error = CanonicalError;
    fn serialize_element<T: Serialize + ?Sized>(
        &mut self,
        value: &T,
    ) -> Result<(), CanonicalError> {
        ser::SerializeSeq::serialize_element(self, value)
    }
    fn end(self) -> Result<String, CanonicalError> {
        Ok(self.close())
    }
}

impl ser::SerializeTupleStruct for Seq {
    type Ok = String;
    type Error = CanonicalError;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), CanonicalError> {
        ser::SerializeSeq::serialize_element(self, value)
    }
    fn end(self) -> Result<String, CanonicalError> {
        Ok(self.close())
    }
}

impl ser::SerializeTupleVariant for Variant<Seq> {
    type Ok = String;
    type Error = CanonicalError;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), CanonicalError> {
        ser::SerializeSeq::serialize_element(&mut self.inner, value)
    }
    fn end(self) -> Result<String, CanonicalError> {
        Ok(tagged(self.name, self.inner.close()))
    }
}

impl ser::SerializeMap for Entries {
    type Ok = String;
    type Error = CanonicalError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), CanonicalError> {
        let k = key.serialize(Canon)?;
        if k.starts_with('{') {
            return Err(CanonicalError(format!("a map key that is a map ({k})")));
        }
        self.key = Some(k);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), CanonicalError> {
        let k = self
            .key
            .take()
            .ok_or_else(|| CanonicalError("a map value without its key".to_string()))?;
        self.entries.push((k, value.serialize(Canon)?));
        Ok(())
    }
    fn end(self) -> Result<String, CanonicalError> {
        Ok(self.close())
    }
}

impl ser::SerializeStruct for Entries {
    type Ok = String;
    type Error = CanonicalError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), CanonicalError> {
        self.entries.push((quote(key), value.serialize(Canon)?));
        Ok(())
    }
    fn end(self) -> Result<String, CanonicalError> {
        Ok(self.close())
    }
}

impl ser::SerializeStructVariant for Variant<Entries> {
    type Ok = String;
    type Error = CanonicalError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), CanonicalError> {
        ser::SerializeStruct::serialize_field(&mut self.inner, key, value)
    }
    fn end(self) -> Result<String, CanonicalError> {
        Ok(tagged(self.name, self.inner.close()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::{BTreeMap, HashMap};

    #[derive(serde::Serialize)]
    struct Ab {
        b: f64,
        a: Option<u32>,
    }

    #[derive(serde::Serialize)]
    struct Ba {
        a: Option<u32>,
        b: f64,
    }

    #[derive(serde::Serialize)]
    enum E {
        Unit,
        New(f64),
        Pair(u8, u8),
        Named { x: i32 },
    }

    /// Field order does not matter; every float bit does (`-0.0`, NaN payloads, the last
    /// ulp); `None` is not `Some(0)`.
    #[test]
    fn order_is_canonical_and_every_bit_counts() {
        let t = |v: &dyn Canonical| v.canon();
        assert_eq!(
            t(&Ab { b: 0.5, a: None }),
            t(&Ba {
                a: None,
                b: "5e-1".parse().unwrap()
            })
        );
        let base = t(&Ab { b: 1.0, a: None });
        for other in [
            t(&Ab {
                b: 1.0 + f64::EPSILON,
                a: None,
            }),
            t(&Ab { b: 1.0, a: Some(0) }),
            t(&Ab { b: -1.0, a: None }),
        ] {
            assert_ne!(base, other);
        }
        assert_ne!(t(&0.0f64), t(&-0.0f64));
        assert_ne!(
            t(&f64::NAN),
            t(&f64::from_bits(f64::NAN.to_bits() ^ 1)),
            "NaN payloads are bits too"
        );
        assert_ne!(t(&f64::INFINITY), t(&f64::NEG_INFINITY));
        assert_ne!(t(&1.0f32), t(&1.0f64));
        assert_ne!(t(&"1"), t(&1u64));
    }

    /// Maps come out sorted whatever their iteration order; variants are tagged by name.
    #[test]
    fn maps_sort_and_variants_are_tagged() {
        let mut h: HashMap<String, u64> = HashMap::new();
        let mut b: BTreeMap<String, u64> = BTreeMap::new();
        for (i, k) in ["zeta", "alpha", "mid", "beta"].iter().enumerate() {
            h.insert(k.to_string(), i as u64);
            b.insert(k.to_string(), i as u64);
        }
        assert_eq!(text(&h).unwrap(), text(&b).unwrap());
        assert_eq!(
            text(&[E::Unit, E::New(2.0), E::Pair(1, 2), E::Named { x: -3 }]).unwrap(),
            "mclab-canonical/1 [\"Unit\",{\"New\":f64:4000000000000000},{\"Pair\":[1,2]},\
             {\"Named\":{\"x\":-3}}]"
        );
        assert_eq!(text("a\"b\n").unwrap(), "mclab-canonical/1 \"a\\\"b\\n\"");
    }

    trait Canonical {
        fn canon(&self) -> String;
    }
    impl<T: Serialize> Canonical for T {
        fn canon(&self) -> String {
            text(self).unwrap()
        }
    }
}
