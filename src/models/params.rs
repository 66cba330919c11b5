//! `k=v,…` parameter lists, as the command line writes them.
//!
//! A value is a number (`0.5`), an RGB triple `r:g:b` (`0.1:0.2:0.3`) or a
//! word (`halfway`). Keys are case-sensitive and may appear once.

use crate::{Error, Result, Spectrum};
use std::collections::BTreeMap;

/// One parameter value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number.
    Number(f64),
    /// An RGB triple.
    Rgb([f64; 3]),
    /// A word (an option such as `lobe=halfway`).
    Word(String),
}

impl Value {
    /// The value as a spectral coefficient (number or RGB).
    pub fn spectrum(&self, key: &str) -> Result<Spectrum> {
        match self {
            Value::Number(v) => Ok(Spectrum::Constant(*v)),
            Value::Rgb(v) => Ok(Spectrum::Rgb(*v)),
            Value::Word(w) => Err(Error::param(key, format!("`{w}` is not a number or r:g:b"))),
        }
    }

    /// The value as a scalar.
    pub fn number(&self, key: &str) -> Result<f64> {
        match self {
            Value::Number(v) => Ok(*v),
            Value::Rgb(_) => Err(Error::param(
                key,
                "a shape parameter is one number shared by all channels, not r:g:b",
            )),
            Value::Word(w) => Err(Error::param(key, format!("`{w}` is not a number"))),
        }
    }

    /// The value as a word.
    pub fn word(&self, key: &str) -> Result<&str> {
        match self {
            Value::Word(w) => Ok(w),
            _ => Err(Error::param(key, "expected a word")),
        }
    }
}

/// A parsed `k=v,…` list, ordered by key.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Params {
    map: BTreeMap<String, Value>,
}

fn parse_number(key: &str, s: &str) -> Result<f64> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| Error::param(key, format!("`{s}` is not a number")))?;
    if !v.is_finite() {
        return Err(Error::param(key, format!("`{s}` is not finite")));
    }
    Ok(v)
}

impl Params {
    /// Parses `k=v,k=v`; an empty string is an empty list.
    pub fn parse(s: &str) -> Result<Self> {
        let mut map = BTreeMap::new();
        for item in s.split(',').map(str::trim).filter(|t| !t.is_empty()) {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| Error::param(item, "expected key=value"))?;
            let (k, v) = (k.trim(), v.trim());
            if k.is_empty() {
                return Err(Error::param(item, "empty key"));
            }
            if v.is_empty() {
                return Err(Error::param(k, "missing value"));
            }
            let value = if v.contains(':') {
                let parts: Vec<&str> = v.split(':').collect();
                if parts.len() != 3 {
                    return Err(Error::param(k, format!("`{v}` is not r:g:b")));
                }
                Value::Rgb([
                    parse_number(k, parts[0])?,
                    parse_number(k, parts[1])?,
                    parse_number(k, parts[2])?,
                ])
            } else if v
                .starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '+' || c == '.')
            {
                Value::Number(parse_number(k, v)?)
            } else {
                Value::Word(v.to_string())
            };
            if map.insert(k.to_string(), value).is_some() {
                return Err(Error::param(k, "given twice"));
            }
        }
        Ok(Params { map })
    }

    /// Inserts or replaces a value.
    pub fn set(&mut self, key: &str, value: Value) {
        self.map.insert(key.to_string(), value);
    }

    /// The value of `key`, if given.
    #[must_use]
    pub fn get(&self, key: &str) -> Option<&Value> {
        self.map.get(key)
    }

    /// Removes and returns the value of `key`.
    pub fn take(&mut self, key: &str) -> Option<Value> {
        self.map.remove(key)
    }

    /// Keys present.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.map.keys().map(String::as_str)
    }

    /// True when no parameter is given.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    /// The parameters whose keys are in `known` (the rest dropped).
    #[must_use]
    pub fn retain_known(&self, known: &[&str]) -> Params {
        Params {
            map: self
                .map
                .iter()
                .filter(|(k, _)| known.contains(&k.as_str()))
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect(),
        }
    }

    /// Errors on the first key that is not in `known` (for `model`).
    pub fn check_known(&self, model: &str, known: &[&str]) -> Result<()> {
        for k in self.map.keys() {
            if !known.contains(&k.as_str()) {
                return Err(Error::param(
                    k,
                    format!(
                        "unknown parameter for {model} (known: {})",
                        known.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A required spectral coefficient.
    pub fn spectrum(&self, key: &str) -> Result<Spectrum> {
        self.get(key)
            .ok_or_else(|| Error::param(key, "missing"))?
            .spectrum(key)
    }

    /// An optional spectral coefficient.
    pub fn spectrum_opt(&self, key: &str) -> Result<Option<Spectrum>> {
        self.get(key).map(|v| v.spectrum(key)).transpose()
    }

    /// A required scalar.
    pub fn number(&self, key: &str) -> Result<f64> {
        self.get(key)
            .ok_or_else(|| Error::param(key, "missing"))?
            .number(key)
    }

    /// An option word parsed with `parse`, or `default` when absent; `choices`
    /// lists the accepted words for the error message.
    pub fn option<T>(
        &self,
        key: &str,
        default: T,
        choices: &[&str],
        parse: impl Fn(&str) -> Option<T>,
    ) -> Result<T> {
        match self.get(key) {
            None => Ok(default),
            Some(v) => {
                let w = v.word(key).map_err(|_| {
                    Error::param(key, format!("expected one of {}", choices.join("|")))
                })?;
                parse(w).ok_or_else(|| {
                    Error::param(key, format!("`{w}` is not one of {}", choices.join("|")))
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_forms() {
        let p = Params::parse("rho_d=0.3, rho_s=0.1:0.2:0.3,lobe=halfway,f=1e3").unwrap();
        assert_eq!(p.get("rho_d"), Some(&Value::Number(0.3)));
        assert_eq!(p.get("rho_s"), Some(&Value::Rgb([0.1, 0.2, 0.3])));
        assert_eq!(p.get("lobe"), Some(&Value::Word("halfway".into())));
        assert_eq!(p.number("f").unwrap(), 1000.0);
    }

    #[test]
    fn errors_name_the_field() {
        for (s, key) in [
            ("f=1abc", "f"),
            ("f", "f"),
            ("f=", "f"),
            ("f=1,f=2", "f"),
            ("rho_d=0.1:0.2", "rho_d"),
            ("f=nan", "f"),
            ("f=1e999", "f"),
        ] {
            // either the parse or the use of the value must fail, naming the key
            let e = Params::parse(s)
                .and_then(|p| p.spectrum(key).map(|_| p))
                .unwrap_err();
            assert!(e.to_string().contains(&format!("`{key}`")), "{s}: {e}");
        }
    }
}
