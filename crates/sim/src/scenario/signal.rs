//! Signals as written (`[reference]` entries, `contact.wall_x`): a number, a knot list or a sine.

use super::*;

/// One signal as written (a `[reference]` entry, `contact.wall_x`): a number, a knot list or a
/// sine table. Serializes back to the same form.
#[derive(Clone, Debug, PartialEq)]
pub enum SignalSpec {
    /// `x = 0.5`
    Constant(f64),
    /// `d_e = [[0.0, 0.05], [30.0, 0.05], [40.0, 0.20]]`
    Knots(Vec<Knot>),
    /// `d_m = { offset = 0.0, amplitude = 0.05, frequency = 0.2, phase = 0.0 }`
    Sine(Sine),
}

const SIGNAL_FORMS: &str =
    "a number, a knot list [[t0, v0], [t1, v1], ...], or a sine { offset, amplitude, frequency, phase }";

impl<'de> Deserialize<'de> for SignalSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{self, MapAccess, SeqAccess, Visitor};
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = SignalSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(SIGNAL_FORMS)
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<SignalSpec, E> {
                Ok(SignalSpec::Constant(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<SignalSpec, E> {
                Ok(SignalSpec::Constant(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<SignalSpec, E> {
                Ok(SignalSpec::Constant(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<SignalSpec, A::Error> {
                let mut knots = Vec::new();
                loop {
                    let bad = |n: usize, why: &str| {
                        de::Error::custom(format!("knot {n} of a knot list must be a pair [t, v] of numbers: {why}"))
                    };
                    match seq.next_element::<Vec<f64>>() {
                        Ok(Some(k)) if k.len() == 2 => knots.push([k[0], k[1]]),
                        Ok(Some(k)) => return Err(bad(knots.len(), &format!("it has {} numbers", k.len()))),
                        Ok(None) => break,
                        Err(e) => {
                            let msg = e.to_string();
                            return Err(bad(knots.len(), msg.trim().lines().last().unwrap_or("")));
                        }
                    }
                }
                Ok(SignalSpec::Knots(knots))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<SignalSpec, A::Error> {
                let (mut offset, mut amplitude, mut frequency, mut phase) = (None, None, None, None);
                while let Some(key) = map.next_key::<String>()? {
                    let slot = match key.as_str() {
                        "offset" => &mut offset,
                        "amplitude" => &mut amplitude,
                        "frequency" => &mut frequency,
                        "phase" => &mut phase,
                        other => {
                            return Err(de::Error::custom(format!(
                                "unknown sine key `{other}`, expected `offset`, `amplitude`, `frequency` or `phase`"
                            )))
                        }
                    };
                    *slot = Some(map.next_value::<f64>()?);
                }
                let need = |v: Option<f64>, k: &str| {
                    v.ok_or_else(|| {
                        de::Error::custom(format!(
                            "a sine needs `amplitude` and `frequency` (`offset` and `phase` default to 0); `{k}` is missing"
                        ))
                    })
                };
                // not `Sine::deserialize`: these messages name the sine's keys (docs/hardening.md)
                Ok(SignalSpec::Sine(Sine {
                    offset: offset.unwrap_or(0.0),
                    amplitude: need(amplitude, "amplitude")?,
                    frequency: need(frequency, "frequency")?,
                    phase: phase.unwrap_or(0.0),
                }))
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for SignalSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            SignalSpec::Constant(v) => s.serialize_f64(*v),
            SignalSpec::Knots(k) => k.serialize(s),
            SignalSpec::Sine(sine) => sine.serialize(s),
        }
    }
}

impl SignalSpec {
    /// The core signal, borrowing the knots.
    pub fn signal(&self) -> Signal<'_> {
        match self {
            SignalSpec::Constant(v) => Signal::Constant(*v),
            SignalSpec::Knots(k) => Signal::Knots(k),
            SignalSpec::Sine(s) => Signal::Sine(*s),
        }
    }
}

/// `[reference]`: x*, y*, d_m*, d_e*; each defaults to the initial value of its coordinate.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ReferenceSection {
    pub x: Option<SignalSpec>,
    pub y: Option<SignalSpec>,
    pub d_m: Option<SignalSpec>,
    pub d_e: Option<SignalSpec>,
    /// Extension: the contact-force set point f_c* \[N\] of the force-regulating laws
    /// (`hybrid-force`, `observer-force`, `admittance`); default 0, unused by the paper's law.
    pub f_c: Option<SignalSpec>,
}

impl ReferenceSection {
    /// Every entry with its key, in file order.
    pub(crate) fn entries(&self) -> [(&'static str, &Option<SignalSpec>); 5] {
        [("x", &self.x), ("y", &self.y), ("d_m", &self.d_m), ("d_e", &self.d_e), ("f_c", &self.f_c)]
    }
}
