//! The first stage of parsing: lines of white-space-separated tokens, each with its
//! 1-based line and column (columns count characters, not bytes). Blank lines and `#`
//! comment lines are dropped here, so later stages only see lines with at least one token.

use super::desc::Span;

/// One white-space-separated token.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Token<'a> {
    pub text: &'a str,
    pub span: Span,
    /// Byte offset just past the token in its line.
    end: usize,
}

/// A line with at least one token.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Line<'a> {
    pub tokens: Vec<Token<'a>>,
    text: &'a str,
}

impl<'a> Line<'a> {
    /// The key or section name that starts the line.
    pub fn first(&self) -> &Token<'a> {
        // The lexer never yields a line without tokens.
        &self.tokens[0]
    }

    /// The values after the first token.
    pub fn values(&self) -> &[Token<'a>] {
        &self.tokens[1..]
    }

    /// Everything after the first token with surrounding white space removed: a text value.
    pub fn rest(&self) -> &'a str {
        self.text[self.first().end..].trim()
    }
}

/// Splits a source into [`Line`]s.
pub struct Lexer<'a> {
    lines: std::str::Lines<'a>,
    number: u32,
}

impl<'a> Lexer<'a> {
    pub fn new(src: &'a str) -> Self {
        let src = src.strip_prefix('\u{feff}').unwrap_or(src);
        Lexer {
            lines: src.lines(),
            number: 0,
        }
    }
}

impl<'a> Iterator for Lexer<'a> {
    type Item = Line<'a>;

    fn next(&mut self) -> Option<Line<'a>> {
        for text in self.lines.by_ref() {
            self.number = self.number.saturating_add(1);
            if text.trim_start().starts_with('#') {
                continue;
            }
            let tokens = tokenize(text, self.number);
            if !tokens.is_empty() {
                return Some(Line { tokens, text });
            }
        }
        None
    }
}

fn tokenize(text: &str, line: u32) -> Vec<Token<'_>> {
    let mut tokens = Vec::new();
    let mut start: Option<(usize, u32)> = None;
    let mut col = 0u32;
    for (i, c) in text.char_indices() {
        col = col.saturating_add(1);
        match (c.is_whitespace(), start) {
            (false, None) => start = Some((i, col)),
            (true, Some((s, scol))) => {
                tokens.push(Token {
                    text: &text[s..i],
                    span: Span { line, col: scol },
                    end: i,
                });
                start = None;
            }
            _ => {}
        }
    }
    if let Some((s, scol)) = start {
        tokens.push(Token {
            text: &text[s..],
            span: Span { line, col: scol },
            end: text.len(),
        });
    }
    tokens
}

/// A section header word: ASCII capitals, digits and underscores, starting with a capital
/// (`CAMERAS`, `SCENE_SETTINGS`, `FORMAT`).
pub fn is_header_word(s: &str) -> bool {
    let mut chars = s.chars();
    chars.next().is_some_and(|c| c.is_ascii_uppercase())
        && chars.all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
}

/// A token that starts a key or header rather than a number: it begins with a letter or `_`
/// and is not one of the spellings of NaN and infinity (those are reported as bad numbers).
pub fn is_word(s: &str) -> bool {
    let starts_like_word = s.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_');
    let lower = s.to_ascii_lowercase();
    starts_like_word && !matches!(lower.as_str(), "nan" | "inf" | "infinity")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spans(src: &str) -> Vec<Vec<(&str, u32, u32)>> {
        Lexer::new(src)
            .map(|l| l.tokens.iter().map(|t| (t.text, t.span.line, t.span.col)).collect())
            .collect()
    }

    #[test]
    fn tokens_carry_line_and_column() {
        let got = spans("a b\n\n  # note\n\tc  d \r\n");
        assert_eq!(
            got,
            vec![vec![("a", 1, 1), ("b", 1, 3)], vec![("c", 4, 2), ("d", 4, 5)]]
        );
    }

    #[test]
    fn columns_count_characters() {
        let got = spans("name Kübel x");
        assert_eq!(got, vec![vec![("name", 1, 1), ("Kübel", 1, 6), ("x", 1, 12)]]);
    }

    #[test]
    fn rest_is_trimmed_text() {
        let line = Lexer::new("name  My  Sphere  ").next().expect("one line");
        assert_eq!(line.rest(), "My  Sphere");
        assert_eq!(Lexer::new("\u{feff}name A").next().map(|l| l.first().span.col), Some(1));
    }

    #[test]
    fn word_classes() {
        assert!(is_header_word("SCENE_SETTINGS") && is_header_word("X2") && !is_header_word("Cameras"));
        assert!(!is_header_word("_A") && !is_header_word(""));
        assert!(is_word("location") && is_word("CUBES") && !is_word("NaN") && !is_word("-1") && !is_word(".5"));
    }
}
