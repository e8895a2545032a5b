//! Shared tokenizer for the ASCII formats: lines, separators, numbers (spec piv.md 2.10, A4).

use crate::piv::error::PivError;

/// Numbered lines (1-based) with CR and trailing blanks removed (spec piv.md A4).
pub fn lines(src: &str) -> impl Iterator<Item = (usize, &str)> {
    src.split('\n').enumerate().map(|(i, l)| (i + 1, l.trim()))
}

/// True when a trimmed line starts like a number (digit, sign, dot, `nan`, `inf`).
pub fn is_numeric_start(line: &str) -> bool {
    let lower = line.get(..3).map(str::to_ascii_lowercase);
    line.starts_with(|c: char| c.is_ascii_digit() || "+-.".contains(c))
        || matches!(lower.as_deref(), Some("nan" | "inf"))
}

/// Fields of a line: split on blanks, and on `,`/`;` unless commas are decimal marks (DaVis).
pub fn tokens(line: &str, decimal_comma: bool) -> impl Iterator<Item = &str> {
    line.split(move |c: char| c.is_whitespace() || (!decimal_comma && (c == ',' || c == ';')))
        .filter(|t| !t.is_empty())
}

/// Parse one number token; a decimal comma is accepted (spec piv.md 2.4).
pub fn number(tok: &str, file: &str, line: usize) -> Result<f64, PivError> {
    let parsed = if tok.contains(',') {
        tok.replace(',', ".").parse::<f64>()
    } else {
        tok.parse::<f64>()
    };
    parsed.map_err(|_| PivError::line(file, line, format!("'{tok}' is not a number")))
}

/// All number tokens of a line (spec piv.md A4).
pub fn numbers(
    line: &str,
    decimal_comma: bool,
    file: &str,
    lineno: usize,
) -> Result<Vec<f64>, PivError> {
    tokens(line, decimal_comma)
        .map(|t| number(t, file, lineno))
        .collect()
}
