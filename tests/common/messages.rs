//! What every message a person reads must be: no Rust `Debug` formatting (`Some(…)`, `None`,
//! `{ … }`), numbers to at most 7 significant digits, no line that echoes a huge value.

/// A message line longer than this echoes a value whole (the longest value quoted is
/// `overturn::text::QUOTE_MAX` characters; a line holds a path, a field and a reason beside it).
pub const LINE_MAX: usize = 600;

/// Significant digits a number in a message may show (`overturn::text::short`).
pub const DIGITS_MAX: usize = 7;

/// Why `message` is not fit for a person, or `None` when it is.
pub fn unreadable(message: &str) -> Option<String> {
    for debug in ["Some(", "None", "{ "] {
        if message.contains(debug) {
            return Some(format!("Debug formatting ({debug}) in: {message}"));
        }
    }
    for line in message.lines() {
        if line.chars().count() > LINE_MAX {
            return Some(format!("a line of {} characters", line.chars().count()));
        }
        for token in numbers(line) {
            if significant(token) > DIGITS_MAX {
                return Some(format!(
                    "the number {token} has more than {DIGITS_MAX} significant digits in: {line}"
                ));
            }
        }
    }
    None
}

/// The decimal numbers of `line` written as values: after a space, `=`, `(`, `[`, `,` or at
/// the start, with a point or an exponent (so that the digits of a path or a count are not
/// taken for them).
fn numbers(line: &str) -> Vec<&str> {
    let b = line.as_bytes();
    let mut v = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = (b[i].is_ascii_digit()
            || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0 || b" =([,".contains(&b[i - 1]));
        if starts {
            let s = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || b".eE".contains(&b[i])
                    || (b"+-".contains(&b[i]) && b"eE".contains(&b[i - 1])))
            {
                i += 1;
            }
            let t = &line[s..i];
            if t.contains(['.', 'e', 'E']) {
                v.push(t);
            }
        } else {
            i += 1;
        }
    }
    v
}

/// The significant digits of a decimal number's mantissa.
fn significant(token: &str) -> usize {
    let mantissa = token.split(['e', 'E']).next().unwrap_or("");
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    digits
        .trim_start_matches('0')
        .trim_end_matches('0')
        .len()
        .max(1)
}
