//! A setting out of its range: the one error every stage gives for a value its caller set (ε,
//! a step, a tolerance, a count, a radius), named by the setting, with the checks that make
//! it. A stage's error wraps it (its kind `<stage>.setting`); the command line names the flag
//! that sets it. A body file's fields are checked by [`crate::body`] against the file instead.

use std::fmt::Display;

/// A setting's value that cannot be used: its name, its value as given, what it must be.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{setting} = {value}: {why}")]
pub struct SettingError {
    /// The setting, by the name of the field that holds it (the binary shows it as its flag).
    pub setting: &'static str,
    /// Its value, as given.
    pub value: String,
    /// What it must be.
    pub why: String,
}

impl SettingError {
    /// The setting `setting` of value `value` and what it must be.
    pub fn new(setting: &'static str, value: impl Display, why: impl Into<String>) -> Self {
        SettingError {
            setting,
            value: crate::text::elide(&value.to_string()),
            why: why.into(),
        }
    }

    /// The number setting `setting` of value `value` (shown to 7 significant digits) and what
    /// it must be.
    pub fn number(setting: &'static str, value: f64, why: impl Into<String>) -> Self {
        Self::new(setting, crate::text::short(value), why)
    }
}

/// ε is a pure number in (0, 1).
pub fn valid_epsilon(eps: f64) -> bool {
    eps.is_finite() && eps > 0.0 && eps < 1.0
}

/// `value` if it is finite and positive.
pub fn positive(setting: &'static str, value: f64) -> Result<f64, SettingError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SettingError::number(
            setting,
            value,
            "must be finite and positive",
        ))
    }
}

/// `eps` if it is an ε, in (0, 1).
pub fn epsilon(setting: &'static str, eps: f64) -> Result<f64, SettingError> {
    if valid_epsilon(eps) {
        Ok(eps)
    } else {
        Err(SettingError::number(setting, eps, "must lie in (0, 1)"))
    }
}

/// `eps` if it is a list of ε, none missing: at least one, each in (0, 1).
pub fn epsilons<'a>(setting: &'static str, eps: &'a [f64]) -> Result<&'a [f64], SettingError> {
    if !eps.is_empty() && eps.iter().all(|e| valid_epsilon(*e)) {
        Ok(eps)
    } else {
        Err(SettingError::new(
            setting,
            crate::text::short_list(eps),
            "must be one ε or more, each in (0, 1)",
        ))
    }
}

/// `n` if it lies in [`min`, `max`].
pub fn count(
    setting: &'static str,
    n: usize,
    min: usize,
    max: usize,
) -> Result<usize, SettingError> {
    if (min..=max).contains(&n) {
        Ok(n)
    } else {
        Err(SettingError::new(
            setting,
            n,
            format!("must lie in [{min}, {max}]"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The edges of each check: what is in is returned, what is out is named with its value.
    #[test]
    fn each_check_takes_its_range_and_names_what_is_out() {
        assert_eq!(positive("dt", 1e-300), Ok(1e-300));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = positive("dt", bad).unwrap_err();
            assert_eq!((e.setting, e.value), ("dt", crate::text::short(bad)));
        }
        assert_eq!(epsilon("eps", 0.5), Ok(0.5));
        for bad in [0.0, 1.0, -0.1, f64::NAN] {
            assert_eq!(
                epsilon("eps", bad).unwrap_err().to_string(),
                format!("eps = {bad}: must lie in (0, 1)")
            );
        }
        assert_eq!(epsilons("eps", &[1e-3, 0.5]), Ok(&[1e-3, 0.5][..]));
        for bad in [&[][..], &[1e-3, 1.0][..], &[f64::NAN][..]] {
            assert_eq!(epsilons("eps", bad).unwrap_err().setting, "eps");
        }
        assert_eq!(positive("dt", -1e308).unwrap_err().value, "-1e308");
        assert_eq!(count("samples", 1, 1, 10), Ok(1));
        assert_eq!(count("samples", 10, 1, 10), Ok(10));
        assert_eq!(
            count("samples", 0, 1, 10).unwrap_err().to_string(),
            "samples = 0: must lie in [1, 10]"
        );
    }
}
