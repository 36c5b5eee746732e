//! Typed errors of the library. The binary maps them to exit codes
//! (docs/design.md §5): [`Error::Input`] is 2, [`Error::Infeasible`] 3,
//! [`Error::TimeLimit`] 4, [`Error::CheckFailed`] 5, everything else 1.

use std::fmt;

/// Where in an input a problem was found: a source name (a file path, or a
/// description such as `<stdin>` or `--dims`), and a 1-based line and column
/// where they are known.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Location {
    /// File path or other name of the input.
    pub source: Option<String>,
    /// 1-based line number.
    pub line: Option<usize>,
    /// 1-based column number.
    pub column: Option<usize>,
}

impl Location {
    /// A location in `source` at `line` (1-based).
    pub fn line(source: &str, line: usize) -> Self {
        Location {
            source: Some(source.to_string()),
            line: Some(line),
            column: None,
        }
    }

    /// A location in `source` at `line` and `column` (1-based).
    pub fn at(source: &str, line: usize, column: usize) -> Self {
        Location {
            source: Some(source.to_string()),
            line: Some(line),
            column: Some(column),
        }
    }

    /// The location of byte `offset` of `text`, the contents of `source`.
    pub fn at_offset(source: &str, text: &str, offset: usize) -> Self {
        let (line, column) = line_col(text, offset);
        Self::at(source, line, column)
    }

    /// A whole input with no line.
    pub fn source(source: &str) -> Self {
        Location {
            source: Some(source.to_string()),
            line: None,
            column: None,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        if let Some(s) = &self.source {
            parts.push(s.clone());
        }
        if let Some(l) = self.line {
            parts.push(format!("line {l}"));
        }
        if let Some(c) = self.column {
            parts.push(format!("column {c}"));
        }
        write!(f, "{}", parts.join(", "))
    }
}

/// Input that does not describe a valid object, with where it was found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    /// Where; may be empty when the input is an argument of a library call.
    pub location: Location,
    /// What was wrong and what was expected.
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let loc = self.location.to_string();
        let message = shown_message(&self.message);
        if loc.is_empty() {
            write!(f, "{message}")
        } else {
            write!(f, "{loc}: {message}")
        }
    }
}

/// Longest token a message shows whole ([`shown_message`]).
pub const MAX_SHOWN_TOKEN: usize = 60;

/// A message as it is shown: control characters other than newline and
/// tab escaped (`\u{0}`), and every token (a run without spaces) of more
/// than [`MAX_SHOWN_TOKEN`] characters cut to its first ones and its
/// length, unless it is a path (has a `/`), and a number of more than
/// [`MAX_SHOWN_DIGITS`] digits shown with an exponent: an input may echo a
/// 1 MB name or a 309-digit number into its message.
pub fn shown_message(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(4096));
    let mut rest = message;
    while !rest.is_empty() {
        let end = rest.find([' ', '\n', '\t']).unwrap_or(rest.len());
        let (token, tail) = rest.split_at(end);
        if let Some(short) = in_exponent_form(token) {
            out.push_str(&short);
            let mut sep = tail.chars();
            if let Some(c) = sep.next() {
                out.push(c);
            }
            rest = sep.as_str();
            continue;
        }
        let n = token.chars().count();
        let cut = n > MAX_SHOWN_TOKEN && !token.contains('/');
        for c in token.chars().take(if cut { MAX_SHOWN_TOKEN } else { n }) {
            if c.is_control() {
                out.extend(c.escape_unicode());
            } else {
                out.push(c);
            }
        }
        if cut {
            // Its closing punctuation stays (a quote, a colon).
            let close: String = token
                .chars()
                .rev()
                .take_while(|c| c.is_ascii_punctuation())
                .take(3)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect();
            out.push_str(&format!("... ({n} characters){close}"));
        }
        let mut sep = tail.chars();
        if let Some(c) = sep.next() {
            out.push(c);
        }
        rest = sep.as_str();
    }
    out
}

/// Most digits a number keeps in a message; a longer one is shown with
/// an exponent (`9.99e308 (309 digits)`).
pub const MAX_SHOWN_DIGITS: usize = 20;

/// `token` with its number in exponent form, where it is one number of
/// more than [`MAX_SHOWN_DIGITS`] digits (a sign, a fraction and the
/// punctuation around it kept: quotes, brackets, a colon).
fn in_exponent_form(token: &str) -> Option<String> {
    let start = token.find(|c: char| !(c.is_ascii_punctuation() && c != '-' && c != '+'))?;
    let end = token
        .rfind(|c: char| !c.is_ascii_punctuation() || c.is_ascii_digit())
        .map_or(token.len(), |i| i + 1);
    if start >= end {
        return None;
    }
    let (open, number, close) = (&token[..start], &token[start..end], &token[end..]);
    let (sign, unsigned) = match number.strip_prefix(['-', '+']) {
        Some(u) => (&number[..1], u),
        None => ("", number),
    };
    let (whole, fraction) = unsigned.split_once('.').unwrap_or((unsigned, ""));
    let digits = whole.len() + fraction.len();
    let numeric = !whole.is_empty()
        && whole.bytes().all(|b| b.is_ascii_digit())
        && fraction.bytes().all(|b| b.is_ascii_digit());
    if !numeric || digits <= MAX_SHOWN_DIGITS {
        return None;
    }
    let lead = whole.trim_start_matches('0');
    let (mantissa, exponent) = if lead.is_empty() {
        // 0.000...0123: the exponent counts the zeros after the point.
        let zeros = fraction.len() - fraction.trim_start_matches('0').len();
        let rest = &fraction[zeros..];
        if rest.is_empty() {
            return Some(format!("{open}{sign}0 ({digits} digits){close}"));
        }
        (rest.to_string(), -(zeros as i64) - 1)
    } else {
        (format!("{lead}{fraction}"), lead.len() as i64 - 1)
    };
    let tail: String = mantissa.chars().skip(1).take(2).collect();
    let shown = if tail.is_empty() {
        mantissa[..1].to_string()
    } else {
        format!("{}.{tail}", &mantissa[..1])
    };
    Some(format!(
        "{open}{sign}{shown}e{exponent} ({digits} digits){close}"
    ))
}

/// `bytes` as text, or bad input naming `source` and the line and column
/// of the first byte that is not UTF-8.
///
/// # Errors
/// [`Error::Input`] when `bytes` is not UTF-8.
pub fn text_of(source: &str, bytes: Vec<u8>) -> Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        // Everything before `at` is UTF-8.
        let good = std::str::from_utf8(&e.as_bytes()[..at]).unwrap_or_default();
        Error::input_at(
            Location::at_offset(source, good, at),
            format!("not a text file (invalid UTF-8: byte {at})"),
        )
    })
}

/// Every error the library returns.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Bad input: a file, a spec or an argument that is not valid. Exit code 2.
    #[error("{0}")]
    Input(InputError),
    /// A request proved impossible (by a theorem or by exhaustive search). Exit code 3.
    #[error("infeasible: {reason}")]
    Infeasible {
        /// What rules it out, in a sentence.
        reason: String,
        /// The column (0-based; prefix size k = column + 1) where the
        /// exhaustive search ran out of candidates, when it was one.
        column: Option<usize>,
        /// The conditions to blame, as `name (line L)`.
        conditions: Vec<String>,
    },
    /// A time limit ended a search before it found a solution. Exit code 4.
    #[error("time limit reached: {reason}")]
    TimeLimit {
        /// How far it got, in a sentence.
        reason: String,
        /// Restarts of the search that was cut.
        restarts: u64,
        /// The condition that blocked the search most, when one did.
        blocking: Option<String>,
    },
    /// A check the user asked for failed (`verify --spec` found a hard
    /// condition unmet, `compare --fail-if-worse` found the net worse).
    /// Exit code 5.
    #[error("check failed: {0}")]
    CheckFailed(String),
    /// A bug: a result failed its own re-check. Exit code 1.
    #[error("internal error: {0}")]
    Internal(String),
    /// Reading or writing failed.
    #[error("{context}: {source}")]
    Io {
        /// What was being read or written.
        context: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// A proof of infeasibility from a theorem (no column involved).
    pub fn infeasible(reason: impl Into<String>, conditions: Vec<String>) -> Self {
        Error::Infeasible {
            reason: reason.into(),
            column: None,
            conditions,
        }
    }

    /// Bad input with no location (an argument of a library call).
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::Input(InputError {
            location: Location::default(),
            message: message.into(),
        })
    }

    /// Bad input at a location.
    pub fn input_at(location: Location, message: impl Into<String>) -> Self {
        Error::Input(InputError {
            location,
            message: message.into(),
        })
    }

    /// Bad input in `source` at a 1-based `line`.
    pub fn at_line(source: &str, line: usize, message: impl Into<String>) -> Self {
        Self::input_at(Location::line(source, line), message)
    }

    /// An I/O failure with a description of what was being done.
    pub fn io(context: impl Into<String>, source: std::io::Error) -> Self {
        Error::Io {
            context: context.into(),
            source,
        }
    }

    /// Attach a source name to an input error that has none (for errors
    /// raised by a parser that does not know the file name).
    pub fn in_source(self, source: &str) -> Self {
        match self {
            Error::Input(mut e) if e.location.source.is_none() => {
                e.location.source = Some(source.to_string());
                Error::Input(e)
            }
            other => other,
        }
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The 1-based line and column (in characters) of byte `offset` of `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Numbers past 20 digits are shown with an exponent, the
    /// punctuation around them kept; shorter ones and other tokens as
    /// they are.
    #[test]
    fn huge_numbers_are_shown_with_an_exponent() {
        let nines = "9".repeat(309);
        for (input, want) in [
            (
                format!("value '{nines}' for"),
                "value '9.99e308 (309 digits)' for".to_string(),
            ),
            (
                format!("m = -{nines}:"),
                "m = -9.99e308 (309 digits):".to_string(),
            ),
            (
                format!("{}1.5", "0".repeat(30)),
                "1.5e0 (32 digits)".to_string(),
            ),
            (
                format!("0.{}42", "0".repeat(25)),
                "4.2e-26 (28 digits)".to_string(),
            ),
            ("(10)".to_string(), "(10)".to_string()),
            (
                "12345678901234567890".to_string(),
                "12345678901234567890".to_string(),
            ),
            (
                format!("1{}", "0".repeat(20)),
                "1.00e20 (21 digits)".to_string(),
            ),
            (
                format!("x{nines}"),
                format!("x{}... (310 characters)", &nines[..59]),
            ),
        ] {
            assert_eq!(shown_message(&input), want, "{input:.40}");
        }
    }
}
