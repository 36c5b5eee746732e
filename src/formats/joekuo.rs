//! Detection of Joe–Kuo direction-number files (the parser is
//! [`crate::net::JoeKuoTable::parse`]).

use super::strip_comment;

fn ints(line: &str) -> Option<Vec<u64>> {
    line.split_whitespace().map(|t| t.parse().ok()).collect()
}

/// True when the text starts like a Joe–Kuo file: a `d s a m_i` header, or
/// two lines `2 s a m_1..m_s`, `3 s a m_1..m_s` whose lengths match their
/// degrees.
pub(super) fn looks_like(text: &str) -> bool {
    let mut data = text.lines().map(strip_comment).filter(|l| !l.is_empty());
    let Some(first) = data.next() else {
        return false;
    };
    let toks: Vec<&str> = first.split_whitespace().collect();
    if toks.len() >= 3 && toks[0] == "d" && toks[1] == "s" {
        return true;
    }
    // `d s a m_1 .. m_s`: s numbers m_c, each odd and below 2^c.
    let matches = |line: &str, d: u64| {
        ints(line).is_some_and(|v| {
            v.len() >= 4
                && v[0] == d
                && v.len() as u64 == 3 + v[1]
                && v[3..]
                    .iter()
                    .enumerate()
                    .all(|(c, &mc)| mc % 2 == 1 && mc >> (c + 1) == 0)
        })
    };
    matches(first, 2) && data.next().is_none_or(|l| matches(l, 3))
}
