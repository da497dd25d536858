//! Exact array lengths, and the key of the first error.
//!
//! serde reads a fixed-length Rust array (`[f64; N]`, a `[lo, hi]` range, `[SignalSpec; 3]`)
//! from the first N entries of a sequence and leaves the rest unread, and toml does not check
//! that they were all read, so a 9-number `q` in a planar file would silently become its first
//! five. Every scenario file is therefore read through [`from_str`]: a deserializer that wraps
//! toml's, keeps the dotted path of the key being read, and, wherever a type asks for a
//! sequence of a fixed length (`deserialize_tuple(N)`: serde's arrays and tuples, the core's
//! `[plant]` and `[actuators]` types included, and any key added later), checks that the
//! sequence has exactly N entries: too many or too few is an error naming the key and both
//! lengths, raised inside the array's value so that toml adds its line and column.
//!
//! A hand-written wrapper (no crate does this check; `serde_path_to_error` keeps only the path):
//! every method forwards to toml's, with the visitor, map, sequence and enum wrapped.

use serde::de::{self, DeserializeOwned, DeserializeSeed, IgnoredAny, MapAccess, SeqAccess, Visitor};
use std::cell::RefCell;
use std::fmt;

/// Read `T` from TOML `text`, with exact array lengths. On error, also the dotted key (`initial.q`,
/// `reference.d_e[2][0]`) whose value or name the error is about, when there is one.
pub(crate) fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, (toml::de::Error, Option<String>)> {
    let ctx = Ctx::default();
    let out = T::deserialize(Strict { inner: toml::Deserializer::new(text), path: String::new(), ctx: &ctx });
    out.map_err(|e| (e, ctx.failed.into_inner()))
}

/// What every wrapper shares: the key of the first (innermost) error, the last key read.
#[derive(Default)]
struct Ctx {
    failed: RefCell<Option<String>>,
    key: RefCell<Option<String>>,
}

impl Ctx {
    fn fail<T, E>(&self, path: &str, r: Result<T, E>) -> Result<T, E> {
        if r.is_err() && self.failed.borrow().is_none() && !path.is_empty() {
            *self.failed.borrow_mut() = Some(path.to_string());
        }
        r
    }
}

fn child(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The message of a wrong length.
fn length_error<E: de::Error>(path: &str, found: usize, want: usize) -> E {
    let entries = if found == 1 { "entry" } else { "entries" };
    E::custom(format!("`{path}` has {found} {entries}: expected an array of length {want}"))
}

struct Strict<'c, D> {
    inner: D,
    path: String,
    ctx: &'c Ctx,
}

impl<'c, D> Strict<'c, D> {
    fn wrap<V>(&self, inner: V, want: Option<usize>) -> Wrap<'c, V> {
        Wrap { inner, path: self.path.clone(), want, ctx: self.ctx }
    }
}

macro_rules! forward {
    ($($m:ident($($arg:ident: $t:ty),*);)*) => {$(
        fn $m<V: Visitor<'de>>(self, $($arg: $t,)* v: V) -> Result<V::Value, D::Error> {
            let w = self.wrap(v, None);
            self.inner.$m($($arg,)* w)
        }
    )*};
}

impl<'de, D: de::Deserializer<'de>> de::Deserializer<'de> for Strict<'_, D> {
    type Error = D::Error;
    forward! {
        deserialize_any(); deserialize_bool(); deserialize_i8(); deserialize_i16(); deserialize_i32();
        deserialize_i64(); deserialize_i128(); deserialize_u8(); deserialize_u16(); deserialize_u32();
        deserialize_u64(); deserialize_u128(); deserialize_f32(); deserialize_f64(); deserialize_char();
        deserialize_str(); deserialize_string(); deserialize_bytes(); deserialize_byte_buf();
        deserialize_option(); deserialize_unit(); deserialize_seq(); deserialize_map();
        deserialize_identifier(); deserialize_ignored_any();
        deserialize_unit_struct(name: &'static str); deserialize_newtype_struct(name: &'static str);
        deserialize_struct(name: &'static str, fields: &'static [&'static str]);
        deserialize_enum(name: &'static str, variants: &'static [&'static str]);
    }
    fn deserialize_tuple<V: Visitor<'de>>(self, len: usize, v: V) -> Result<V::Value, D::Error> {
        let w = self.wrap(v, Some(len));
        self.inner.deserialize_tuple(len, w)
    }
    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        len: usize,
        v: V,
    ) -> Result<V::Value, D::Error> {
        let w = self.wrap(v, Some(len));
        self.inner.deserialize_tuple_struct(name, len, w)
    }
    fn is_human_readable(&self) -> bool {
        self.inner.is_human_readable()
    }
}

/// A seed whose deserializer is wrapped (at `path`).
struct Seed<'c, S> {
    seed: S,
    path: String,
    ctx: &'c Ctx,
}

impl<'de, S: DeserializeSeed<'de>> DeserializeSeed<'de> for Seed<'_, S> {
    type Value = S::Value;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<S::Value, D::Error> {
        self.seed.deserialize(Strict { inner: d, path: self.path, ctx: self.ctx })
    }
}

/// A visitor whose maps, sequences, enums and inner values are wrapped; `want`: the exact
/// length of the sequence it is asked for.
struct Wrap<'c, V> {
    inner: V,
    path: String,
    want: Option<usize>,
    ctx: &'c Ctx,
}

macro_rules! pass {
    ($($m:ident($t:ty);)*) => {$(
        fn $m<E: de::Error>(self, x: $t) -> Result<V::Value, E> {
            self.inner.$m(x)
        }
    )*};
}

impl<'de, V: Visitor<'de>> Visitor<'de> for Wrap<'_, V> {
    type Value = V::Value;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        self.inner.expecting(f)
    }
    pass! {
        visit_bool(bool); visit_i8(i8); visit_i16(i16); visit_i32(i32); visit_i64(i64); visit_i128(i128);
        visit_u8(u8); visit_u16(u16); visit_u32(u32); visit_u64(u64); visit_u128(u128); visit_f32(f32);
        visit_f64(f64); visit_char(char); visit_bytes(&[u8]); visit_borrowed_bytes(&'de [u8]);
        visit_byte_buf(Vec<u8>);
    }
    // strings may be keys: the map reads the last one after each key
    fn visit_str<E: de::Error>(self, x: &str) -> Result<V::Value, E> {
        *self.ctx.key.borrow_mut() = Some(x.to_string());
        self.inner.visit_str(x)
    }
    fn visit_borrowed_str<E: de::Error>(self, x: &'de str) -> Result<V::Value, E> {
        *self.ctx.key.borrow_mut() = Some(x.to_string());
        self.inner.visit_borrowed_str(x)
    }
    fn visit_string<E: de::Error>(self, x: String) -> Result<V::Value, E> {
        *self.ctx.key.borrow_mut() = Some(x.clone());
        self.inner.visit_string(x)
    }
    fn visit_none<E: de::Error>(self) -> Result<V::Value, E> {
        self.inner.visit_none()
    }
    fn visit_unit<E: de::Error>(self) -> Result<V::Value, E> {
        self.inner.visit_unit()
    }
    fn visit_some<D: de::Deserializer<'de>>(self, d: D) -> Result<V::Value, D::Error> {
        self.inner.visit_some(Strict { inner: d, path: self.path, ctx: self.ctx })
    }
    fn visit_newtype_struct<D: de::Deserializer<'de>>(self, d: D) -> Result<V::Value, D::Error> {
        self.inner.visit_newtype_struct(Strict { inner: d, path: self.path, ctx: self.ctx })
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<V::Value, A::Error> {
        let mut s = Seq { seq, path: self.path, n: 0, ended: false, ctx: self.ctx };
        let r = self.inner.visit_seq(&mut s);
        let Some(want) = self.want else { return r };
        let r = match r {
            // the type read its `want` entries: any left over is one too many
            Ok(v) => {
                let mut found = s.n;
                while s.seq.next_element::<IgnoredAny>()?.is_some() {
                    found += 1;
                }
                if found == want {
                    Ok(v)
                } else {
                    Err(length_error(&s.path, found, want))
                }
            }
            // too few (serde's "invalid length"): the same message as too many
            Err(_) if s.ended && s.n < want => Err(length_error(&s.path, s.n, want)),
            Err(e) => Err(e),
        };
        self.ctx.fail(&s.path, r)
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<V::Value, A::Error> {
        self.inner.visit_map(Map { map, path: self.path, key: String::new(), ctx: self.ctx })
    }
    fn visit_enum<A: de::EnumAccess<'de>>(self, data: A) -> Result<V::Value, A::Error> {
        self.inner.visit_enum(Enum { data, path: self.path, ctx: self.ctx })
    }
}

struct Seq<'c, A> {
    seq: A,
    path: String,
    /// Entries read so far.
    n: usize,
    /// Whether the sequence was read to its end.
    ended: bool,
    ctx: &'c Ctx,
}

impl<'de, A: SeqAccess<'de>> SeqAccess<'de> for Seq<'_, A> {
    type Error = A::Error;
    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<Option<T::Value>, A::Error> {
        let path = format!("{}[{}]", self.path, self.n);
        let r = self.seq.next_element_seed(Seed { seed, path: path.clone(), ctx: self.ctx });
        match r {
            Ok(Some(_)) => self.n += 1,
            Ok(None) => self.ended = true,
            Err(_) => {}
        }
        self.ctx.fail(&path, r)
    }
    fn size_hint(&self) -> Option<usize> {
        self.seq.size_hint()
    }
}

struct Map<'c, A> {
    map: A,
    path: String,
    /// The dotted path of the last key read.
    key: String,
    ctx: &'c Ctx,
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for Map<'_, A> {
    type Error = A::Error;
    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, A::Error> {
        *self.ctx.key.borrow_mut() = None;
        let r = self.map.next_key_seed(Seed { seed, path: self.path.clone(), ctx: self.ctx });
        let name = self.ctx.key.borrow_mut().take().unwrap_or_default();
        self.key = child(&self.path, &name);
        self.ctx.fail(&self.key, r)
    }
    fn next_value_seed<S: DeserializeSeed<'de>>(&mut self, seed: S) -> Result<S::Value, A::Error> {
        let r = self.map.next_value_seed(Seed { seed, path: self.key.clone(), ctx: self.ctx });
        self.ctx.fail(&self.key, r)
    }
    fn size_hint(&self) -> Option<usize> {
        self.map.size_hint()
    }
}

struct Enum<'c, A> {
    data: A,
    path: String,
    ctx: &'c Ctx,
}

impl<'de, 'c, A: de::EnumAccess<'de>> de::EnumAccess<'de> for Enum<'c, A> {
    type Error = A::Error;
    type Variant = Variant<'c, A::Variant>;
    fn variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> Result<(S::Value, Self::Variant), A::Error> {
        let r = self.data.variant_seed(Seed { seed, path: self.path.clone(), ctx: self.ctx });
        let (v, variant) = self.ctx.fail(&self.path, r)?;
        Ok((v, Variant { variant, path: self.path, ctx: self.ctx }))
    }
}

struct Variant<'c, A> {
    variant: A,
    path: String,
    ctx: &'c Ctx,
}

impl<'de, A: de::VariantAccess<'de>> de::VariantAccess<'de> for Variant<'_, A> {
    type Error = A::Error;
    fn unit_variant(self) -> Result<(), A::Error> {
        self.variant.unit_variant()
    }
    fn newtype_variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> Result<S::Value, A::Error> {
        self.variant.newtype_variant_seed(Seed { seed, path: self.path, ctx: self.ctx })
    }
    fn tuple_variant<V: Visitor<'de>>(self, len: usize, v: V) -> Result<V::Value, A::Error> {
        self.variant.tuple_variant(len, Wrap { inner: v, path: self.path, want: Some(len), ctx: self.ctx })
    }
    fn struct_variant<V: Visitor<'de>>(self, fields: &'static [&'static str], v: V) -> Result<V::Value, A::Error> {
        self.variant.struct_variant(fields, Wrap { inner: v, path: self.path, want: None, ctx: self.ctx })
    }
}
