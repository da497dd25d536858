//! One table, two types: a core type and the file's extra keys of the same section.

use super::*;

/// [`ExtraKeys::KEYS`] and [`ExtraKeys::read`] of a section whose extra keys are its fields of
/// the same names, listed once (in the order messages list them): each key's value is read into
/// its field.
macro_rules! fields_as_keys {
    ($($field:ident),+ $(,)?) => {
        const KEYS: &'static [&'static str] = &[$(stringify!($field)),+];
        fn read<'de, A: serde::de::MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<(), A::Error> {
            match key {
                $(stringify!($field) => self.$field = map.next_value()?,)+
                _ => return Err(<A::Error as serde::de::Error>::custom(format!("`{key}` is not one of {:?}", Self::KEYS))),
            }
            Ok(())
        }
    };
}
pub(crate) use fields_as_keys;

/// The keys a section has besides those of its core type `T` (e.g. `plant.model` besides
/// [`PlantParams`]).
pub trait ExtraKeys: Default {
    /// The extra keys.
    const KEYS: &'static [&'static str];
    /// Whether messages list them before the core type's keys.
    const FIRST: bool;
    /// How many of the core type's keys messages list first (default none; `[contact]` lists its
    /// wall's `model` first). Messages list the core keys before `AFTER`, then the first
    /// [`ExtraKeys::CORE_AFTER`] of [`Self::KEYS`], then the other core keys, then the other keys.
    const AFTER: usize = 0;
    /// How many of [`Self::KEYS`] messages list before the core type's other keys (default: all of
    /// them when [`Self::FIRST`], none otherwise): a section whose keys were once one struct's
    /// keeps its message's order.
    const CORE_AFTER: usize = if Self::FIRST { Self::KEYS.len() } else { 0 };
    /// Read the value of `key` (one of [`Self::KEYS`]) from `map`.
    fn read<'de, A: serde::de::MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<(), A::Error>;
}

/// One TOML table read as a core type `T` (its derived `Deserialize`, defaults and all) plus the
/// extra keys `X`. Unlike `#[serde(flatten)]` it keeps `deny_unknown_fields`: an unknown key is an
/// error at the key's line and column listing every allowed key of the section.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Keyed<T, X> {
    /// The core type's keys.
    pub core: T,
    /// The others.
    pub extra: X,
}

impl<'de, T: Deserialize<'de>, X: ExtraKeys> Deserialize<'de> for Keyed<T, X> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut extra = X::default();
        let core = T::deserialize(intercept(d, &mut extra))?;
        Ok(Keyed { core, extra })
    }
}

/// A deserializer for a struct that reads the extra keys `X` into `extra` and hands the others to
/// the struct (for a section whose extra keys are a field of its own, as `[contact]`'s wall).
pub(crate) fn intercept<D, X>(inner: D, extra: &mut X) -> intercept::Intercept<'_, D, X> {
    intercept::Intercept { inner, extra }
}

pub(crate) mod intercept {
    //! `T::deserialize` sees a deserializer whose struct maps skip (and read) the extra keys.
    use super::ExtraKeys;
    use serde::de::{self, DeserializeSeed, MapAccess, Visitor};
    use std::fmt;

    pub(crate) struct Intercept<'x, D, X> {
        pub(super) inner: D,
        pub(super) extra: &'x mut X,
    }

    impl<'de, D: de::Deserializer<'de>, X: ExtraKeys> de::Deserializer<'de> for Intercept<'_, D, X> {
        type Error = D::Error;
        fn deserialize_any<V: Visitor<'de>>(self, v: V) -> Result<V::Value, D::Error> {
            self.inner.deserialize_any(v)
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _name: &'static str,
            fields: &'static [&'static str],
            v: V,
        ) -> Result<V::Value, D::Error> {
            self.inner.deserialize_map(Wrap { inner: v, fields, extra: self.extra })
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf option
            unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier ignored_any
        }
    }

    struct Wrap<'x, V, X> {
        inner: V,
        fields: &'static [&'static str],
        extra: &'x mut X,
    }

    impl<'de, V: Visitor<'de>, X: ExtraKeys> Visitor<'de> for Wrap<'_, V, X> {
        type Value = V::Value;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            self.inner.expecting(f)
        }
        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<V::Value, A::Error> {
            self.inner.visit_map(Map { map, fields: self.fields, extra: self.extra })
        }
    }

    struct Map<'x, A, X> {
        map: A,
        fields: &'static [&'static str],
        extra: &'x mut X,
    }

    enum Key<K> {
        Core(K),
        Extra(&'static str),
    }

    impl<'de, A: MapAccess<'de>, X: ExtraKeys> MapAccess<'de> for Map<'_, A, X> {
        type Error = A::Error;
        fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, A::Error> {
            let mut seed = Some(seed);
            loop {
                let key = KeySeed::<K, X> { seed: &mut seed, fields: self.fields, extra: std::marker::PhantomData };
                match self.map.next_key_seed(key)? {
                    None => return Ok(None),
                    Some(Key::Core(k)) => return Ok(Some(k)),
                    Some(Key::Extra(name)) => self.extra.read(name, &mut self.map)?,
                }
            }
        }
        fn next_value_seed<S: DeserializeSeed<'de>>(&mut self, seed: S) -> Result<S::Value, A::Error> {
            self.map.next_value_seed(seed)
        }
    }

    /// Reads a key: an extra key, a key of the core type (handed to its field seed), or an error
    /// (raised here, inside the map's key, so that it carries the key's line and column).
    struct KeySeed<'s, K, X> {
        seed: &'s mut Option<K>,
        fields: &'static [&'static str],
        extra: std::marker::PhantomData<X>,
    }

    impl<'de, K: DeserializeSeed<'de>, X: ExtraKeys> DeserializeSeed<'de> for KeySeed<'_, K, X> {
        type Value = Key<K::Value>;
        fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
            d.deserialize_str(self)
        }
    }

    impl<'de, K: DeserializeSeed<'de>, X: ExtraKeys> Visitor<'de> for KeySeed<'_, K, X> {
        type Value = Key<K::Value>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a key")
        }
        fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
            if let Some(k) = X::KEYS.iter().find(|k| **k == v) {
                return Ok(Key::Extra(k));
            }
            if self.fields.contains(&v) {
                let seed = self.seed.take().expect("one core key per call");
                return seed.deserialize(de::value::StrDeserializer::<E>::new(v)).map(Key::Core);
            }
            let (core_a, core_b) = self.fields.split_at(X::AFTER.min(self.fields.len()));
            let (keys_a, keys_b) = X::KEYS.split_at(X::CORE_AFTER.min(X::KEYS.len()));
            let all: Vec<String> =
                core_a.iter().chain(keys_a).chain(core_b).chain(keys_b).map(|k| format!("`{k}`")).collect();
            // the text of serde's `unknown_field` (whose list must be 'static)
            Err(E::custom(match all.len() {
                0 => format!("unknown field `{v}`, there are no fields"),
                1 => format!("unknown field `{v}`, expected {}", all[0]),
                2 => format!("unknown field `{v}`, expected {} or {}", all[0], all[1]),
                _ => format!("unknown field `{v}`, expected one of {}", all.join(", ")),
            }))
        }
    }
}
