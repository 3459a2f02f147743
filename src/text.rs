//! How values appear in the text a person reads (errors, summaries, warnings): numbers to at
//! most 7 significant digits, long values cut with their length given. No message shows a
//! value through Rust's `Debug` (`Some(…)`, `None`, `{ … }`): it names what is missing in words.

/// The longest value quoted whole in a message; longer ones are cut with their length given.
pub const QUOTE_MAX: usize = 60;

/// `text` for a message: whole if short, else its start and its length.
pub fn elide(text: &str) -> String {
    if text.chars().count() <= QUOTE_MAX {
        text.to_owned()
    } else {
        let head: String = text.chars().take(QUOTE_MAX).collect();
        format!("{head}… ({} characters)", text.chars().count())
    }
}

/// `x` to at most 7 significant digits, in exponent form when very large or small: how
/// numbers appear in messages.
pub fn short(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let rounded: f64 = format!("{x:.6e}").parse().unwrap_or(x);
    if (1e-4..1e7).contains(&rounded.abs()) {
        format!("{rounded}")
    } else {
        format!("{rounded:e}")
    }
}

/// A list of numbers for a message, each [`short`], elided when long: `[0.001, 0.5]`.
pub fn short_list(xs: &[f64]) -> String {
    let inner = xs.iter().map(|x| short(*x)).collect::<Vec<_>>().join(", ");
    format!("[{}]", elide(&inner))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers() {
        assert_eq!(short(0.1 + 0.2), "0.3");
        assert_eq!(short(1e300), "1e300");
        assert_eq!(short(1e308), "1e308");
        assert_eq!(short(-1.0), "-1");
        assert_eq!(short(1.0 / 3.0), "0.3333333");
        assert_eq!(short(1.234_567_89e-9), "1.234568e-9");
        assert_eq!(short(f64::NAN), "NaN");
        assert_eq!(short_list(&[1e-3, 0.5]), "[0.001, 0.5]");
    }

    #[test]
    fn elided_values_keep_their_length() {
        let long = "x".repeat(1000);
        let e = elide(&long);
        assert!(e.len() < 100 && e.contains("1000 characters"), "{e}");
        assert_eq!(elide("short"), "short");
    }
}
