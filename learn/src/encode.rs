//! State encoders: named discrete variables combined into one dense index, and the interval
//! discretiser that turns a continuous quantity into such a variable.

use serde::{Deserialize, Serialize};

/// Errors of the state encoders.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EncodeError {
    #[error("state variable `{name}` must have at least one value")]
    EmptyVariable { name: String },
    #[error("state variable `{name}` appears twice")]
    DuplicateVariable { name: String },
    #[error("the state space is too large to index ({what})")]
    TooManyStates { what: String },
    #[error("expected {expected} values, got {got}")]
    WrongArity { expected: usize, got: usize },
    #[error("value {value} of `{name}` is out of range 0..{size}")]
    ValueOutOfRange {
        name: String,
        value: usize,
        size: usize,
    },
    #[error("state index {index} is out of range 0..{states}")]
    IndexOutOfRange { index: usize, states: usize },
    #[error("intervals need low < high (both finite) and at least one interval: got low {low}, high {high}, {count} intervals")]
    BadIntervals { low: f64, high: f64, count: usize },
    #[error("concurrency encoder: {0}")]
    Concurrency(String),
}

/// A named discrete state variable taking the values `0..size`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Variable {
    pub name: String,
    pub size: usize,
}

impl Variable {
    pub fn new(name: impl Into<String>, size: usize) -> Self {
        Variable {
            name: name.into(),
            size,
        }
    }
}

/// What a state index means: the variables of the encoder that produced it. Stored with every
/// saved table so that a table learnt with another encoding is refused.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct EncoderDescription {
    /// Free-form name of the state space (e.g. "base-building v2").
    pub name: String,
    pub variables: Vec<Variable>,
}

impl EncoderDescription {
    /// The number of states (product of the variable sizes); `None` on overflow.
    pub fn state_count(&self) -> Option<usize> {
        self.variables
            .iter()
            .try_fold(1usize, |n, v| n.checked_mul(v.size))
    }
}

/// Mixed-radix product of named discrete variables. The first variable varies fastest:
/// `index = v0 + n0 * (v1 + n1 * (v2 + ...))`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProductEncoder {
    name: String,
    variables: Vec<Variable>,
    /// `strides[k]` = product of the sizes before variable k.
    strides: Vec<usize>,
    states: usize,
}

impl ProductEncoder {
    /// An encoder over `variables`, in order. Sizes must be at least 1, names distinct.
    pub fn new(
        name: impl Into<String>,
        variables: impl IntoIterator<Item = Variable>,
    ) -> Result<Self, EncodeError> {
        let variables: Vec<Variable> = variables.into_iter().collect();
        let mut strides = Vec::with_capacity(variables.len());
        let mut states = 1usize;
        for (k, v) in variables.iter().enumerate() {
            if v.size == 0 {
                return Err(EncodeError::EmptyVariable {
                    name: v.name.clone(),
                });
            }
            if variables[..k].iter().any(|w| w.name == v.name) {
                return Err(EncodeError::DuplicateVariable {
                    name: v.name.clone(),
                });
            }
            strides.push(states);
            states = states
                .checked_mul(v.size)
                .ok_or_else(|| EncodeError::TooManyStates {
                    what: format!("product of {} variables", variables.len()),
                })?;
        }
        Ok(ProductEncoder {
            name: name.into(),
            variables,
            strides,
            states,
        })
    }

    /// An encoder from a saved description.
    pub fn from_description(description: &EncoderDescription) -> Result<Self, EncodeError> {
        ProductEncoder::new(
            description.name.clone(),
            description.variables.iter().cloned(),
        )
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    pub fn state_count(&self) -> usize {
        self.states
    }

    /// The position of the variable called `name`.
    pub fn position(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    pub fn description(&self) -> EncoderDescription {
        EncoderDescription {
            name: self.name.clone(),
            variables: self.variables.clone(),
        }
    }

    /// The index of the state whose variables take `values` (one per variable, in order).
    #[inline]
    pub fn encode(&self, values: &[usize]) -> Result<usize, EncodeError> {
        if values.len() != self.variables.len() {
            return Err(EncodeError::WrongArity {
                expected: self.variables.len(),
                got: values.len(),
            });
        }
        let mut index = 0;
        for ((&value, v), &stride) in values.iter().zip(&self.variables).zip(&self.strides) {
            if value >= v.size {
                return Err(EncodeError::ValueOutOfRange {
                    name: v.name.clone(),
                    value,
                    size: v.size,
                });
            }
            index += value * stride;
        }
        Ok(index)
    }

    /// Writes the variable values of state `index` into `out` (one slot per variable).
    pub fn decode_into(&self, index: usize, out: &mut [usize]) -> Result<(), EncodeError> {
        if index >= self.states {
            return Err(EncodeError::IndexOutOfRange {
                index,
                states: self.states,
            });
        }
        if out.len() != self.variables.len() {
            return Err(EncodeError::WrongArity {
                expected: self.variables.len(),
                got: out.len(),
            });
        }
        let mut rest = index;
        for (slot, v) in out.iter_mut().zip(&self.variables) {
            *slot = rest % v.size;
            rest /= v.size;
        }
        Ok(())
    }

    /// The variable values of state `index`.
    pub fn decode(&self, index: usize) -> Result<Vec<usize>, EncodeError> {
        let mut out = vec![0; self.variables.len()];
        self.decode_into(index, &mut out)?;
        Ok(out)
    }

    /// The variable values of state `index`, with their names (for display).
    pub fn decode_named(&self, index: usize) -> Result<Vec<(&str, usize)>, EncodeError> {
        let values = self.decode(index)?;
        Ok(self
            .variables
            .iter()
            .map(|v| v.name.as_str())
            .zip(values)
            .collect())
    }
}

/// Discretises a continuous quantity into `count` equal intervals between `low` and `high`;
/// everything below `low` falls in the first, everything above `high` in the last (section 4.4.3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Intervals {
    low: f64,
    high: f64,
    count: usize,
}

impl Intervals {
    pub fn new(low: f64, high: f64, count: usize) -> Result<Self, EncodeError> {
        if !(low.is_finite() && high.is_finite() && low < high && count >= 1) {
            return Err(EncodeError::BadIntervals { low, high, count });
        }
        Ok(Intervals { low, high, count })
    }

    pub fn low(&self) -> f64 {
        self.low
    }

    pub fn high(&self) -> f64 {
        self.high
    }

    /// The number of intervals (the size of the variable).
    pub fn count(&self) -> usize {
        self.count
    }

    /// This discretiser as a state variable.
    pub fn variable(&self, name: impl Into<String>) -> Variable {
        Variable::new(name, self.count)
    }

    /// The interval `x` falls in. NaN falls in the first.
    #[inline]
    pub fn index(&self, x: f64) -> usize {
        let scaled = (x - self.low) / (self.high - self.low) * self.count as f64;
        if scaled >= self.count as f64 {
            self.count - 1
        } else if scaled > 0.0 {
            scaled as usize
        } else {
            0
        }
    }

    /// The bounds `[from, to)` of interval `k` (the outer two extend to infinity in use).
    pub fn bounds(&self, k: usize) -> (f64, f64) {
        let width = (self.high - self.low) / self.count as f64;
        (
            self.low + width * k as f64,
            self.low + width * (k + 1) as f64,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base_building() -> ProductEncoder {
        ProductEncoder::new(
            "base",
            [
                Variable::new("labs", 5),
                Variable::new("mex", 20),
                Variable::new("solar", 20),
            ],
        )
        .unwrap()
    }

    #[test]
    fn product_round_trips_every_state() {
        let e = base_building();
        assert_eq!(e.state_count(), 2000);
        let mut seen = vec![false; 2000];
        for labs in 0..5 {
            for mex in 0..20 {
                for solar in 0..20 {
                    let i = e.encode(&[labs, mex, solar]).unwrap();
                    assert!(!seen[i]);
                    seen[i] = true;
                    assert_eq!(e.decode(i).unwrap(), vec![labs, mex, solar]);
                }
            }
        }
        assert_eq!(
            e.encode(&[1, 0, 0]).unwrap(),
            1,
            "first variable varies fastest"
        );
        assert_eq!(
            e.decode_named(1999).unwrap(),
            vec![("labs", 4), ("mex", 19), ("solar", 19)]
        );
    }

    #[test]
    fn product_rejects_bad_input() {
        let e = base_building();
        assert!(matches!(
            e.encode(&[5, 0, 0]),
            Err(EncodeError::ValueOutOfRange { .. })
        ));
        assert!(matches!(
            e.encode(&[0, 0]),
            Err(EncodeError::WrongArity { .. })
        ));
        assert!(matches!(
            e.decode(2000),
            Err(EncodeError::IndexOutOfRange { .. })
        ));
        assert!(ProductEncoder::new("x", [Variable::new("a", 0)]).is_err());
        assert!(ProductEncoder::new("x", [Variable::new("a", 2), Variable::new("a", 3)]).is_err());
        assert!(
            ProductEncoder::new("x", (0..70).map(|k| Variable::new(format!("v{k}"), 2))).is_err()
        );
        let d = e.description();
        assert_eq!(d.state_count(), Some(2000));
        assert_eq!(ProductEncoder::from_description(&d).unwrap(), e);
    }

    #[test]
    fn intervals_clamp_and_divide_evenly() {
        let iv = Intervals::new(-10.0, 10.0, 4).unwrap();
        assert_eq!(iv.index(-1e9), 0);
        assert_eq!(iv.index(-10.0), 0);
        assert_eq!(iv.index(-5.01), 0);
        assert_eq!(iv.index(-5.0), 1);
        assert_eq!(iv.index(0.0), 2);
        assert_eq!(iv.index(9.99), 3);
        assert_eq!(iv.index(10.0), 3);
        assert_eq!(iv.index(1e9), 3);
        assert_eq!(iv.index(f64::NAN), 0);
        assert_eq!(iv.bounds(1), (-5.0, 0.0));
        assert!(Intervals::new(1.0, 1.0, 3).is_err());
        assert!(Intervals::new(0.0, 1.0, 0).is_err());
    }
}
