//! From scene text to a [`SceneDesc`].
//!
//! Parsing runs in two steps. The [`lexer`](super::lexer) splits the text into lines of
//! tokens with their line and column. This module walks those lines: a header line opens a
//! section, a `name` line opens an entry, and every other line is a key whose value is read
//! by the shape the key tables of [`schema`](super::schema) give it (numbers, integers, a
//! word, text, rows on the following lines, a matrix). Once an entry is complete, its values
//! are moved into the typed description, filling defaults and checking what needs more than
//! one line (required keys, the camera frame, mesh indices).
//!
//! The parser never panics and never stops at the first problem it can step over: it
//! collects up to [`MAX_ERRORS`] errors, each at the offending token, and returns the first
//! in file order with the others in [`SceneError::more`]. Unknown keys and keys given twice
//! are warnings ([`Parsed::warnings`]); the library prints nothing itself.
//!
//! Matrices are written row by row, as Blender prints a `Matrix`: the translation is the
//! last number of the first three rows. They are stored as glam's column-major [`Mat4`]
//! (`Mat4::from_cols_array(rows).transpose()`), so `matrix.transform_point3` applies them.

use super::desc::{
    AreaShape, CameraDesc, Dialect, LightDesc, LightKind, LobeDesc, LobeKind, MaterialDesc, MeshData, MeshDesc,
    ObjectDesc, PrimitiveKind, PrincipledDesc, SceneDesc, SensorFit, SettingsDesc, Span,
};
use super::error::{Diagnostic, SceneError};
use super::lexer::{is_header_word, is_word, Lexer, Line, Token};
use super::schema::{KeySpec, Section, ValueKind, LOBE_KINDS};
use glam::{DVec3, Mat4, Vec2, Vec3};
use std::iter::Peekable;
use std::path::Path;

/// The newest `FORMAT raytracer N` this parser reads.
pub const FORMAT_VERSION: u32 = 1;

/// Parsing stops after this many errors.
pub const MAX_ERRORS: usize = 20;

/// A parsed scene file: the description and what looked wrong but did not stop loading.
#[derive(Clone, Debug)]
pub struct Parsed {
    pub desc: SceneDesc,
    pub warnings: Vec<Diagnostic>,
}

/// Parses the text of a scene file. `path` is only used in messages and as
/// `desc.source` (relative texture and mesh paths resolve against its directory).
pub fn parse_str(src: &str, path: &Path) -> Result<Parsed, SceneError> {
    Parser::new(src, path).file()
}

/// Reads and parses a scene file.
pub fn load(path: &Path) -> Result<Parsed, SceneError> {
    let bytes =
        std::fs::read(path).map_err(|e| SceneError::whole_file(path, format!("cannot read the scene file: {e}")))?;
    match std::str::from_utf8(&bytes) {
        Ok(src) => parse_str(src, path),
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
            let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            let col = String::from_utf8_lossy(&good[line_start..]).chars().count() + 1;
            let span = Span {
                line: saturate(line),
                col: saturate(col),
            };
            let byte = bytes.get(e.valid_up_to()).copied().unwrap_or(0);
            Err(SceneError::at(
                path,
                span,
                format!("the file is not UTF-8 text (byte 0x{byte:02x})"),
            ))
        }
    }
}

fn saturate(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// An error before the path is attached.
#[derive(Debug)]
struct Problem {
    span: Span,
    message: String,
}

type Res<T> = Result<T, Problem>;

fn problem(span: Span, message: impl Into<String>) -> Problem {
    Problem {
        span,
        message: message.into(),
    }
}

/// `1 number`, `3 numbers`, `2 entries`.
fn count_of(n: usize, noun: &str) -> String {
    match (n, noun) {
        (1, _) => format!("1 {noun}"),
        (_, "entry") => format!("{n} entries"),
        (_, "vertex") => format!("{n} vertices"),
        _ => format!("{n} {noun}s"),
    }
}

// ---- Values ------------------------------------------------------------------------------

/// A key's value, shaped by its [`ValueKind`].
#[derive(Clone, Debug, PartialEq)]
enum Value {
    Numbers(Vec<f32>),
    /// `Integers` and `Counts`, range-checked when read.
    Integers(Vec<i64>),
    Bool(bool),
    Word(String),
    Text(String),
    /// Rows of numbers, flattened.
    Rows(Vec<f32>),
    /// Rows of indices, flattened, with the location of each index.
    Indices(Vec<u32>, Vec<Span>),
    Matrix(Mat4),
}

fn number(t: &Token) -> Res<f32> {
    match t.text.parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        // `1e39`, `-1e400`: a number, but not one an f32 holds.
        Ok(_) if t.text.bytes().any(|b| b.is_ascii_digit()) => Err(problem(
            t.span,
            format!("number `{}` is out of range (the largest is about 3.4e38)", t.text),
        )),
        Ok(_) => Err(problem(t.span, format!("expected a finite number, found `{}`", t.text))),
        Err(_) => Err(problem(t.span, format!("expected a number, found `{}`", t.text))),
    }
}

/// An integer in `min..=max`; `min == 0` makes it a count.
fn integer(t: &Token, min: i64, max: i64) -> Res<i64> {
    let expected = if min == 0 {
        "a non-negative integer"
    } else {
        "an integer"
    };
    let digits = t.text.strip_prefix(['+', '-']).unwrap_or(t.text);
    match t.text.parse::<i64>() {
        Ok(v) if v < 0 && min == 0 => Err(problem(t.span, format!("expected {expected}, found `{}`", t.text))),
        Ok(v) if (min..=max).contains(&v) => Ok(v),
        _ if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) => {
            Err(problem(t.span, format!("integer `{}` is out of range", t.text)))
        }
        _ => Err(problem(t.span, format!("expected {expected}, found `{}`", t.text))),
    }
}

fn count(t: &Token) -> Res<u32> {
    integer(t, 0, u32::MAX.into()).map(|v| u32::try_from(v).unwrap_or(u32::MAX))
}

/// Checks that exactly `n` values follow `key` on its line. Missing values are reported at
/// the key, surplus ones at the first surplus value.
fn expect_count(key: &Token, values: &[Token], n: usize, what: &str) -> Res<()> {
    if values.len() == n {
        return Ok(());
    }
    let at = values.get(n).map_or(key.span, |t| t.span);
    Err(problem(
        at,
        format!("expected {what} after `{}`, found {}", key.text, values.len()),
    ))
}

/// The one value after `key`.
fn single<'v, 't>(key: &Token, values: &'v [Token<'t>], what: &str) -> Res<&'v Token<'t>> {
    expect_count(key, values, 1, what)?;
    values
        .first()
        .ok_or_else(|| problem(key.span, format!("expected {what} after `{}`", key.text)))
}

/// A text value: the rest of the line, not empty.
fn text(line: &Line) -> Res<String> {
    match line.rest() {
        "" => Err(problem(
            line.first().span,
            format!("expected text after `{}`, found end of line", line.first().text),
        )),
        text => Ok(text.to_string()),
    }
}

// ---- Entries -----------------------------------------------------------------------------

#[derive(Debug)]
struct Field {
    key: &'static str,
    span: Span,
    value: Value,
}

/// The values of one entry (or of `SCENE_SETTINGS`) until they are moved into the
/// description. The typed getters take a value out, so what is left at the end was not
/// used.
#[derive(Debug)]
struct Entry {
    section: Section,
    name: String,
    /// The `name` line (the header for `SCENE_SETTINGS`).
    span: Span,
    fields: Vec<Field>,
    /// An error inside the entry has been reported; its checks and building are skipped.
    failed: bool,
}

impl Entry {
    fn new(section: Section, name: String, span: Span) -> Self {
        Entry {
            section,
            name,
            span,
            fields: Vec::new(),
            failed: false,
        }
    }

    /// Adds a value; a key given twice keeps the last value and returns the earlier span.
    fn insert(&mut self, field: Field) -> Option<Span> {
        match self.fields.iter_mut().find(|f| f.key == field.key) {
            Some(old) => Some(std::mem::replace(old, field).span),
            None => {
                self.fields.push(field);
                None
            }
        }
    }

    fn has(&self, key: &str) -> bool {
        self.fields.iter().any(|f| f.key == key)
    }

    fn take(&mut self, key: &str) -> Option<Field> {
        let i = self.fields.iter().position(|f| f.key == key)?;
        Some(self.fields.remove(i))
    }

    fn numbers(&mut self, key: &str) -> Option<(Vec<f32>, Span)> {
        match self.take(key)? {
            Field {
                value: Value::Numbers(v),
                span,
                ..
            } => Some((v, span)),
            _ => None,
        }
    }

    fn number(&mut self, key: &str, default: f32) -> f32 {
        match self.numbers(key) {
            Some((v, _)) => v.first().copied().unwrap_or(default),
            None => default,
        }
    }

    fn vec2(&mut self, key: &str, default: (f32, f32)) -> (f32, f32) {
        match self.numbers(key).as_ref().map(|(v, _)| v.as_slice()) {
            Some(&[x, y]) => (x, y),
            _ => default,
        }
    }

    fn vec3_at(&mut self, key: &str) -> Option<(Vec3, Span)> {
        match self.numbers(key)? {
            (v, span) if v.len() == 3 => Some((Vec3::from_slice(&v), span)),
            _ => None,
        }
    }

    fn vec3(&mut self, key: &str, default: Vec3) -> Vec3 {
        self.vec3_at(key).map_or(default, |(v, _)| v)
    }

    fn integers(&mut self, key: &str) -> Option<(Vec<i64>, Span)> {
        match self.take(key)? {
            Field {
                value: Value::Integers(v),
                span,
                ..
            } => Some((v, span)),
            _ => None,
        }
    }

    fn int(&mut self, key: &str, default: i32) -> i32 {
        let v = self.integers(key).and_then(|(v, _)| v.first().copied());
        v.and_then(|v| i32::try_from(v).ok()).unwrap_or(default)
    }

    fn count(&mut self, key: &str, default: u32) -> u32 {
        let v = self.integers(key).and_then(|(v, _)| v.first().copied());
        v.and_then(|v| u32::try_from(v).ok()).unwrap_or(default)
    }

    fn flag(&mut self, key: &str, default: bool) -> bool {
        match self.take(key) {
            Some(Field {
                value: Value::Bool(b), ..
            }) => b,
            _ => default,
        }
    }

    fn text_at(&mut self, key: &str) -> Option<(String, Span)> {
        match self.take(key)? {
            Field {
                value: Value::Text(s) | Value::Word(s),
                span,
                ..
            } => Some((s, span)),
            _ => None,
        }
    }

    fn text(&mut self, key: &str) -> Option<String> {
        self.text_at(key).map(|(s, _)| s)
    }

    fn matrix(&mut self, key: &str) -> Option<Mat4> {
        match self.take(key)? {
            Field {
                value: Value::Matrix(m),
                ..
            } => Some(m),
            _ => None,
        }
    }

    fn rows(&mut self, key: &str) -> Option<(Vec<f32>, Span)> {
        match self.take(key)? {
            Field {
                value: Value::Rows(v),
                span,
                ..
            } => Some((v, span)),
            _ => None,
        }
    }

    fn indices(&mut self, key: &str) -> Option<(Vec<u32>, Vec<Span>, Span)> {
        match self.take(key)? {
            Field {
                value: Value::Indices(v, spans),
                span,
                ..
            } => Some((v, spans, span)),
            _ => None,
        }
    }

    /// "camera `Camera`", for messages.
    fn title(&self) -> String {
        format!("{} `{}`", self.section.noun(), self.name)
    }

    fn missing(&self, key: &str) -> Problem {
        problem(self.span, format!("missing required key `{key}` for {}", self.title()))
    }
}

// ---- The parser --------------------------------------------------------------------------

struct Parser<'a> {
    path: &'a Path,
    lines: Peekable<Lexer<'a>>,
    desc: SceneDesc,
    warnings: Vec<Diagnostic>,
    errors: Vec<Problem>,
    /// The sections seen so far and their header locations.
    seen: Vec<(Section, Span)>,
}

impl<'a> Parser<'a> {
    fn new(src: &'a str, path: &'a Path) -> Self {
        Parser {
            path,
            lines: Lexer::new(src).peekable(),
            desc: SceneDesc {
                source: path.to_path_buf(),
                dialect: Dialect::Seed,
                settings: SettingsDesc::default(),
                cameras: Vec::new(),
                lights: Vec::new(),
                objects: Vec::new(),
                meshes: Vec::new(),
            },
            warnings: Vec::new(),
            errors: Vec::new(),
            seen: Vec::new(),
        }
    }

    fn file(mut self) -> Result<Parsed, SceneError> {
        // A malformed or too new `FORMAT` line makes the rest meaningless: stop there.
        if let Err(p) = self.format_line() {
            self.errors.push(p);
        } else {
            while !self.full() {
                let Some(line) = self.lines.next() else { break };
                let first = line.first();
                if is_header_word(first.text) {
                    self.section(&line);
                } else if is_word(first.text) {
                    self.error(problem(
                        first.span,
                        format!(
                            "key `{}` is outside a section: the file must start with a section header such as `SCENE_SETTINGS`",
                            first.text
                        ),
                    ));
                    self.skip_value_lines();
                } else {
                    self.error(problem(
                        first.span,
                        format!("expected a section header, found `{}`", first.text),
                    ));
                    self.skip_value_lines();
                }
            }
        }
        let Parser {
            path,
            desc,
            warnings,
            mut errors,
            ..
        } = self;
        if errors.is_empty() {
            return Ok(Parsed { desc, warnings });
        }
        errors.sort_by_key(|p| p.span);
        let mut all = errors.into_iter().map(|p| SceneError::at(path, p.span, p.message));
        let mut first = all
            .next()
            .unwrap_or_else(|| SceneError::whole_file(path, "invalid scene"));
        first.more = all.collect();
        Err(first)
    }

    fn full(&self) -> bool {
        self.errors.len() >= MAX_ERRORS
    }

    fn error(&mut self, p: Problem) {
        if !self.full() {
            self.errors.push(p);
        }
    }

    fn warn(&mut self, span: Span, message: impl Into<String>) {
        self.warnings.push(Diagnostic::at(self.path, span, message));
    }

    /// The optional `FORMAT raytracer N` first line.
    fn format_line(&mut self) -> Res<()> {
        let Some(line) = self.lines.next_if(|l| l.first().text == "FORMAT") else {
            return Ok(());
        };
        let key = line.first();
        let values = line.values();
        match values.first() {
            Some(t) if t.text == "raytracer" => {}
            Some(t) => {
                return Err(problem(
                    t.span,
                    format!("expected `raytracer` after `FORMAT`, found `{}`", t.text),
                ))
            }
            None => {
                return Err(problem(
                    key.span,
                    "expected `raytracer` after `FORMAT`, found end of line",
                ))
            }
        }
        let Some(v) = values.get(1) else {
            return Err(problem(
                key.span,
                "expected a version number after `FORMAT raytracer`, found end of line",
            ));
        };
        let version = count(v)?;
        if let Some(t) = values.get(2) {
            return Err(problem(
                t.span,
                format!("expected nothing after the format version, found `{}`", t.text),
            ));
        }
        if version == 0 || version > FORMAT_VERSION {
            return Err(problem(
                v.span,
                format!("unsupported format version {version}: this program reads `FORMAT raytracer {FORMAT_VERSION}`"),
            ));
        }
        self.desc.dialect = Dialect::Raytracer(version);
        Ok(())
    }

    /// The next line of the current section, or `None` at the next header or the end.
    fn next_in_section(&mut self) -> Option<Line<'a>> {
        if self.full() {
            return None;
        }
        self.lines.next_if(|l| !is_header_word(l.first().text))
    }

    /// Skips the lines that start with a number: the rest of a value that was not read.
    fn skip_value_lines(&mut self) {
        while self.lines.next_if(|l| !is_word(l.first().text)).is_some() {}
    }

    fn section(&mut self, line: &Line<'a>) {
        let head = line.first();
        let Some(section) = Section::from_header(head.text) else {
            let message = if head.text == "FORMAT" {
                "`FORMAT` must be the first line of the file".to_string()
            } else {
                let known: Vec<_> = Section::ALL.iter().map(|s| s.header()).collect();
                format!("unknown section `{}`; the sections are {}", head.text, known.join(", "))
            };
            self.error(problem(head.span, message));
            while self.next_in_section().is_some() {}
            return;
        };
        if let Some(&(_, first)) = self.seen.iter().find(|(s, _)| *s == section) {
            self.error(problem(
                head.span,
                format!("duplicate section `{}` (first at line {})", head.text, first.line),
            ));
        }
        self.seen.push((section, head.span));

        if !section.has_entries() {
            if let Some(t) = line.values().first() {
                self.error(problem(
                    t.span,
                    format!("expected nothing after `{}`, found `{}`", head.text, t.text),
                ));
            }
            let mut entry = Entry::new(section, String::new(), head.span);
            while let Some(line) = self.next_in_section() {
                self.field(&mut entry, &line);
            }
            self.finish(entry);
            return;
        }

        let declared = match single(head, line.values(), "1 integer").and_then(count) {
            Ok(n) => Some(n),
            Err(p) => {
                self.error(p);
                None
            }
        };
        let mut found = 0usize;
        let mut current: Option<Entry> = None;
        while let Some(line) = self.next_in_section() {
            let key = line.first();
            if key.text == "name" {
                if let Some(done) = current.take() {
                    self.finish(done);
                }
                found += 1;
                let mut entry = Entry::new(section, String::new(), key.span);
                match text(&line) {
                    Ok(name) => entry.name = name,
                    Err(p) => {
                        self.error(p);
                        entry.failed = true;
                    }
                }
                current = Some(entry);
            } else if let Some(entry) = current.as_mut() {
                self.field(entry, &line);
            } else {
                self.error(problem(
                    key.span,
                    format!(
                        "`{}` comes before the first `name` of {}: each entry starts with its `name` line",
                        key.text, head.text
                    ),
                ));
                self.skip_value_lines();
            }
        }
        if let Some(done) = current {
            self.finish(done);
        }
        if let Some(n) = declared.map(|n| n as usize) {
            if n != found {
                let follow = if found == 1 { "follows" } else { "follow" };
                let message = format!("{} declares {} but {found} {follow}", head.text, count_of(n, "entry"));
                self.error(problem(head.span, message));
            }
        }
    }

    /// Reads one key line (and the lines its value spans) into `entry`.
    fn field(&mut self, entry: &mut Entry, line: &Line<'a>) {
        let key = line.first();
        if !is_word(key.text) {
            self.error(problem(key.span, format!("expected a key, found `{}`", key.text)));
            self.skip_value_lines();
            entry.failed = true;
            return;
        }
        let Some(spec) = entry.section.key(key.text) else {
            self.warn(
                key.span,
                format!(
                    "unknown key `{}` in {}; it is ignored",
                    key.text,
                    entry.section.header()
                ),
            );
            self.skip_value_lines();
            return;
        };
        match self.value(spec, line) {
            Ok(value) => {
                if let Some(first) = entry.insert(Field {
                    key: spec.canonical(),
                    span: key.span,
                    value,
                }) {
                    self.warn(
                        key.span,
                        format!(
                            "`{}` is given twice for {} (first at line {}); the last value is used",
                            key.text,
                            entry.title(),
                            first.line
                        ),
                    );
                }
            }
            Err(p) => {
                self.error(p);
                self.skip_value_lines();
                entry.failed = true;
            }
        }
    }

    /// Reads the value of `spec` from its line and, for rows and matrices, the lines after.
    fn value(&mut self, spec: &KeySpec, line: &Line<'a>) -> Res<Value> {
        let key = line.first();
        let values = line.values();
        let each = |f: fn(&Token) -> Res<i64>| values.iter().map(f).collect::<Res<Vec<_>>>();
        match spec.kind {
            ValueKind::Numbers(n) => {
                expect_count(key, values, n, &count_of(n, "number"))?;
                Ok(Value::Numbers(values.iter().map(number).collect::<Res<_>>()?))
            }
            ValueKind::Integers(n) => {
                expect_count(key, values, n, &count_of(n, "integer"))?;
                Ok(Value::Integers(each(|t| integer(t, i32::MIN.into(), i32::MAX.into()))?))
            }
            ValueKind::Counts(n) => {
                expect_count(key, values, n, &count_of(n, "integer"))?;
                Ok(Value::Integers(each(|t| count(t).map(i64::from))?))
            }
            ValueKind::Bool => {
                let t = single(key, values, "0 or 1")?;
                match t.text {
                    "0" => Ok(Value::Bool(false)),
                    "1" => Ok(Value::Bool(true)),
                    _ => Err(problem(t.span, format!("expected 0 or 1, found `{}`", t.text))),
                }
            }
            ValueKind::Word(choices) => {
                let t = single(key, values, "1 word")?;
                if !choices.is_empty() && !choices.contains(&t.text) {
                    let list = choices.join(", ");
                    return Err(problem(
                        t.span,
                        format!("expected one of {list} after `{}`, found `{}`", key.text, t.text),
                    ));
                }
                Ok(Value::Word(t.text.to_string()))
            }
            ValueKind::Text => text(line).map(Value::Text),
            ValueKind::Rows {
                width,
                integers,
                count: fixed,
            } => {
                let n_token = single(key, values, "1 integer")?;
                let n = count(n_token)?;
                if let Some(c) = fixed.filter(|&c| c != n as usize) {
                    return Err(problem(
                        n_token.span,
                        format!("expected `{} {c}`, found `{} {n}`", key.text, key.text),
                    ));
                }
                let what = format!("`{} {n}`", key.text);
                let n = n as usize;
                if integers {
                    let (mut idx, mut spans) = (Vec::new(), Vec::new());
                    self.rows(key, &what, n, width, "integer", |t| {
                        idx.push(count(t)?);
                        spans.push(t.span);
                        Ok(())
                    })?;
                    Ok(Value::Indices(idx, spans))
                } else {
                    let mut v = Vec::new();
                    self.rows(key, &what, n, width, "number", |t| {
                        v.push(number(t)?);
                        Ok(())
                    })?;
                    Ok(Value::Rows(v))
                }
            }
            ValueKind::Matrix => {
                if let Some(t) = values.first() {
                    return Err(problem(
                        t.span,
                        format!(
                            "expected nothing after `{}` (its 4 rows follow on the next lines), found `{}`",
                            key.text, t.text
                        ),
                    ));
                }
                let mut rows = Vec::with_capacity(16);
                self.rows(key, &format!("`{}`", key.text), 4, 4, "number", |t| {
                    rows.push(number(t)?);
                    Ok(())
                })?;
                let mut cols = [0.0; 16];
                cols.iter_mut().zip(&rows).for_each(|(c, r)| *c = *r);
                // The file is row-major, glam column-major.
                Ok(Value::Matrix(Mat4::from_cols_array(&cols).transpose()))
            }
        }
    }

    /// Reads `n` lines of `width` values after `key`, handing each token to `each`. The rows
    /// end early at a line that starts with a word (the next key or header).
    fn rows(
        &mut self,
        key: &Token,
        what: &str,
        n: usize,
        width: usize,
        noun: &str,
        mut each: impl FnMut(&Token) -> Res<()>,
    ) -> Res<()> {
        for i in 0..n {
            let Some(line) = self.lines.next_if(|l| !is_word(l.first().text)) else {
                let rows = format!("{} of {}", count_of(n, "line"), count_of(width, noun));
                return Err(problem(key.span, format!("expected {rows} after {what}, found {i}")));
            };
            if line.tokens.len() != width {
                let at = line.tokens.get(width).unwrap_or(line.first()).span;
                let message = format!(
                    "expected {} on each line after {what}, found {}",
                    count_of(width, noun),
                    line.tokens.len()
                );
                return Err(problem(at, message));
            }
            line.tokens.iter().try_for_each(&mut each)?;
        }
        Ok(())
    }

    /// Checks a complete entry and moves it into the description.
    fn finish(&mut self, mut entry: Entry) {
        if entry.failed {
            return;
        }
        let missing = entry
            .section
            .keys()
            .find(|k| k.required && k.name != "name" && !entry.has(k.canonical()));
        if let Some(k) = missing {
            self.error(entry.missing(k.name));
            return;
        }
        let built = match entry.section {
            Section::Settings => {
                self.desc.settings = settings(&mut entry);
                Ok(())
            }
            Section::Cameras => camera(&mut entry).map(|c| self.desc.cameras.push(c)),
            Section::Lights => light(&mut entry).map(|l| self.desc.lights.push(l)),
            Section::Spheres => object(&mut entry, PrimitiveKind::Sphere).map(|o| self.desc.objects.push(o)),
            Section::Cubes => object(&mut entry, PrimitiveKind::Cube).map(|o| self.desc.objects.push(o)),
            Section::Planes => {
                let corners = plane_corners(&mut entry);
                object(&mut entry, PrimitiveKind::Plane { corners }).map(|o| self.desc.objects.push(o))
            }
            Section::Toruses => {
                let major_radius = entry.number("major_radius", 1.0);
                let minor_radius = entry.number("minor_radius", 0.25);
                let kind = PrimitiveKind::Torus {
                    major_radius,
                    minor_radius,
                };
                object(&mut entry, kind).map(|o| self.desc.objects.push(o))
            }
            Section::Cylinders | Section::Cones => {
                let radius = entry.number("radius", 1.0);
                let depth = entry.number("depth", 2.0);
                let kind = if entry.section == Section::Cones {
                    PrimitiveKind::Cone { radius, depth }
                } else {
                    PrimitiveKind::Cylinder { radius, depth }
                };
                object(&mut entry, kind).map(|o| self.desc.objects.push(o))
            }
            Section::Meshes => mesh(&mut entry).map(|m| self.desc.meshes.push(m)),
        };
        if let Err(p) = built {
            self.error(p);
        }
        // Every value is taken by the builders above; anything left is a key the schema has
        // and the description does not.
        for f in std::mem::take(&mut entry.fields) {
            self.warn(
                f.span,
                format!("`{}` has no effect in {}", f.key, entry.section.header()),
            );
        }
    }
}

// ---- From entries to the description -----------------------------------------------------

fn settings(e: &mut Entry) -> SettingsDesc {
    let d = SettingsDesc::default();
    SettingsDesc {
        background_color: e.vec3("background_color", d.background_color),
        background_strength: e.number("background_strength", d.background_strength),
        ambient_light: e.vec3("ambient_light", d.ambient_light),
        frame_current: e.int("frame_current", d.frame_current),
        frame_start: e.int("frame_start", d.frame_start),
        frame_end: e.int("frame_end", d.frame_end),
        fps: e.number("fps", d.fps),
        max_bounces: e.count("max_bounces", d.max_bounces),
        diffuse_bounces: e.count("diffuse_bounces", d.diffuse_bounces),
        glossy_bounces: e.count("glossy_bounces", d.glossy_bounces),
        transmission_bounces: e.count("transmission_bounces", d.transmission_bounces),
        transparent_bounces: e.count("transparent_bounces", d.transparent_bounces),
        view_transform: e.text("view_transform").or(d.view_transform),
        look: e.text("look").or(d.look),
        display_device: e.text("display_device").or(d.display_device),
        ocio_config: e.text("ocio_config").or(d.ocio_config),
        exposure: e.number("exposure", d.exposure),
        gamma: e.number("gamma", d.gamma),
        samples: e.has("samples").then(|| e.count("samples", 1)).or(d.samples),
        shutter_curve: e.rows("shutter_curve").map(|(v, _)| v).or(d.shutter_curve),
        film_transparent: e.flag("film_transparent", d.film_transparent),
        film_transparent_glass: e.flag("film_transparent_glass", d.film_transparent_glass),
        render_region: e
            .numbers("render_region")
            .and_then(|(v, _)| <[f32; 4]>::try_from(v.as_slice()).ok())
            .or(d.render_region),
        crop_to_region: e.flag("crop_to_region", d.crop_to_region),
        seed: e
            .integers("seed")
            .and_then(|(v, _)| v.first().map(|&s| s as u64))
            .or(d.seed),
        animated_seed: e.flag("animated_seed", d.animated_seed),
        time_limit: e.number("time_limit", d.time_limit),
        adaptive_sampling: e.flag("adaptive_sampling", d.adaptive_sampling),
        adaptive_threshold: e.number("adaptive_threshold", d.adaptive_threshold),
        denoising: e.flag("denoising", d.denoising),
        pixel_filter_type: e.text("pixel_filter_type").or(d.pixel_filter_type),
        clamp_direct: e.number("clamp_direct", d.clamp_direct),
        clamp_indirect: e.number("clamp_indirect", d.clamp_indirect),
        filter_width: e.number("filter_width", d.filter_width),
        blur_glossy: e.number("blur_glossy", d.blur_glossy),
        caustics_reflective: e.flag("caustics_reflective", d.caustics_reflective),
        caustics_refractive: e.flag("caustics_refractive", d.caustics_refractive),
        motion_blur: e.flag("motion_blur", d.motion_blur),
        motion_blur_shutter: e.number("motion_blur_shutter", d.motion_blur_shutter),
        film_exposure: e.number("film_exposure", d.film_exposure),
        dither: e.number("dither_intensity", d.dither),
        extra: e
            .text("motion_blur_position")
            .map(|p| ("motion_blur_position".to_string(), vec![p]))
            .into_iter()
            .collect(),
    }
}

/// A unit vector along `v`, or an error at `span` when `v` is zero.
fn unit(key: &str, v: DVec3, span: Span) -> Res<DVec3> {
    let len = v.length();
    if len > 0.0 && len.is_finite() {
        Ok(v / len)
    } else {
        Err(problem(span, format!("`{key}` is the zero vector")))
    }
}

/// The camera's unit gaze and the unit up made perpendicular to it (Gram–Schmidt), in f64
/// so that huge or tiny inputs normalise exactly.
fn camera_frame(gaze: (Vec3, Span), up: (Vec3, Span)) -> Res<(Vec3, Vec3)> {
    let g = unit("gaze", gaze.0.as_dvec3(), gaze.1)?;
    let u = unit("up", up.0.as_dvec3(), up.1)?;
    let perp = u - g * u.dot(g);
    if perp.length() <= 1e-6 {
        return Err(problem(up.1, "`up` is parallel to `gaze`"));
    }
    Ok((g.as_vec3(), perp.normalize().as_vec3()))
}

fn camera(e: &mut Entry) -> Res<CameraDesc> {
    let location = e.vec3("location", Vec3::ZERO);
    let gaze = e.vec3_at("gaze").ok_or_else(|| e.missing("gaze"))?;
    let up = e.vec3_at("up").ok_or_else(|| e.missing("up"))?;
    let (gaze, up) = camera_frame(gaze, up)?;
    let resolution = match e.integers("resolution") {
        Some((v, span)) => match *v.as_slice() {
            [w, h] if w > 0 && h > 0 => (u32::try_from(w).unwrap_or(1), u32::try_from(h).unwrap_or(1)),
            [w, h] => {
                return Err(problem(
                    span,
                    format!("expected a resolution of at least 1 1, found `{w} {h}`"),
                ))
            }
            _ => (1920, 1080),
        },
        None => (1920, 1080),
    };
    let sensor_fit = match e.text("sensor_fit").as_deref() {
        Some("HORIZONTAL") => SensorFit::Horizontal,
        Some("VERTICAL") => SensorFit::Vertical,
        _ => SensorFit::Auto,
    };
    Ok(CameraDesc {
        span: e.span,
        name: e.name.clone(),
        location,
        gaze,
        up,
        focal_mm: e.number("focal", 50.0),
        sensor_mm: e.vec2("sensor", (36.0, 24.0)),
        sensor_fit,
        shift: e.vec2("shift", (0.0, 0.0)),
        resolution,
        clip_start: e.number("clip_start", 0.1),
        clip_end: e.number("clip_end", 100.0),
        dof_enabled: e.flag("dof_enabled", false),
        focus_distance: e.number("focus_distance", 10.0),
        aperture_fstop: e.number("aperture_fstop", 2.8),
        aperture_blades: e.count("aperture_blades", 0),
        camera_type: e.text("camera_type").unwrap_or_else(|| "PERSP".to_string()),
        matrix: e.matrix("matrix"),
        motion: motion(e)?,
    })
}

fn light(e: &mut Entry) -> Res<LightDesc> {
    // Every key is read whatever the type, so none is reported unused.
    let light_type = e.text("light_type");
    let spot_size = e.number("spot_size", std::f32::consts::FRAC_PI_4);
    let spot_blend = e.number("spot_blend", 0.15);
    let shape = match e.text("area_shape").as_deref() {
        Some("RECTANGLE") => AreaShape::Rectangle,
        Some("DISK") => AreaShape::Disk,
        Some("ELLIPSE") => AreaShape::Ellipse,
        _ => AreaShape::Square,
    };
    let size_x = e.number("area_size", 0.25);
    let size_y = e.number("area_size_y", 0.25);
    let angle = e.number("angle", 0.00918);
    let shadow_soft_size = e.number("shadow_soft_size", 0.0);
    let kind = match light_type.as_deref() {
        Some("SUN") => LightKind::Sun,
        Some("SPOT") => LightKind::Spot {
            size: spot_size,
            blend: spot_blend,
        },
        Some("AREA") => {
            // Square and disk lights have one size, like Blender's `size`.
            let y = if matches!(shape, AreaShape::Square | AreaShape::Disk) {
                size_x
            } else {
                size_y
            };
            LightKind::Area {
                shape,
                size: (size_x, y),
            }
        }
        _ => LightKind::Point,
    };
    let direction = match e.vec3_at("direction") {
        Some((v, span)) => unit("direction", v.as_dvec3(), span)?.as_vec3(),
        None => Vec3::NEG_Z,
    };
    Ok(LightDesc {
        span: e.span,
        name: e.name.clone(),
        soft_size: if kind == LightKind::Sun {
            angle
        } else {
            shadow_soft_size
        },
        kind,
        location: e.vec3("location", Vec3::ZERO),
        direction,
        power: e.number("intensity", 0.0),
        color: e.vec3("color", Vec3::ONE),
        cast_shadows: e.flag("cast_shadows", true),
        matrix: e.matrix("matrix"),
        angle,
        exposure: e.number("exposure", 0.0),
        use_soft_falloff: e.flag("use_soft_falloff", true),
        visible_camera: e.flag("visible_camera", false),
        area_normalize: e.flag("area_normalize", true),
    })
}

/// Keys kept as text in `extra` because no stage reads them yet.
const MATERIAL_EXTRA: [&str; 3] = [
    "material_name",
    "material_texture_interpolation",
    "material_bump_colorspace",
];

// `..d`: a field another stage adds to `MaterialDesc` keeps its default until it is read here.
#[allow(clippy::needless_update)]
fn material(e: &mut Entry) -> MaterialDesc {
    let d = MaterialDesc::default();
    let mapping = [
        e.vec3_at("material_texture_mapping_location"),
        e.vec3_at("material_texture_mapping_rotation"),
        e.vec3_at("material_texture_mapping_scale"),
    ];
    let texture_mapping = mapping.iter().any(Option::is_some).then(|| {
        let [l, r, s] = mapping.map(|m| m.map(|(v, _)| v));
        (l.unwrap_or(Vec3::ZERO), r.unwrap_or(Vec3::ZERO), s.unwrap_or(Vec3::ONE))
    });
    let colors = [
        e.vec3_at("material_checker_color1"),
        e.vec3_at("material_checker_color2"),
    ];
    let scale = e
        .numbers("material_checker_scale")
        .and_then(|(v, _)| v.first().copied());
    // Blender's Checker Texture defaults for what is not given.
    let checker = (colors.iter().any(Option::is_some) || scale.is_some()).then(|| {
        let [c1, c2] = colors.map(|c| c.map(|(v, _)| v));
        (
            c1.unwrap_or(Vec3::splat(0.8)),
            c2.unwrap_or(Vec3::splat(0.2)),
            scale.unwrap_or(5.0),
        )
    });
    let extra = MATERIAL_EXTRA
        .iter()
        .filter_map(|&k| Some((k.to_string(), vec![e.text(k)?])))
        .collect();
    MaterialDesc {
        diffuse: e.vec3("material_diffuse", d.diffuse),
        specular: e.vec3("material_specular", d.specular),
        ambient: e.vec3("material_ambient", d.ambient),
        shininess: e.number("material_shininess", d.shininess),
        glossiness: e.number("material_glossiness", d.glossiness),
        reflectivity: e.number("material_reflectivity", d.reflectivity),
        transparency: e.number("material_transparency", d.transparency),
        refractive_index: e.number("material_refractive_index", d.refractive_index),
        texture: e.text("material_texture"),
        bump_map: e.text("material_bump_map"),
        bump_strength: e.number("material_bump_strength", d.bump_strength),
        emission: e.vec3("material_emission", d.emission),
        emission_strength: e.number("material_emission_strength", d.emission_strength),
        lobes: lobes(e),
        texture_tint: e.vec3("material_texture_tint", d.texture_tint),
        texture_colorspace: e.text("material_texture_colorspace"),
        texture_extension: e.text("material_texture_extension"),
        texture_coordinates: e.text("material_texture_coordinates"),
        texture_mapping,
        checker,
        bump_distance: e.number("material_bump_distance", d.bump_distance),
        bump_invert: e.flag("material_bump_invert", d.bump_invert),
        extra,
        ..d
    }
}

/// The `material_bsdf_<kind>` blocks, kind by kind in [`LOBE_KINDS`] order, row by row.
fn lobes(e: &mut Entry) -> Vec<LobeDesc> {
    let mut lobes = Vec::new();
    for kind in LOBE_KINDS {
        let key = format!("material_bsdf_{kind}");
        let width = match e.section.key(&key).map(|k| k.kind) {
            Some(ValueKind::Rows { width, .. }) => width,
            _ => continue,
        };
        if let Some((rows, _)) = e.rows(&key) {
            lobes.extend(rows.chunks_exact(width).filter_map(|row| lobe(kind, row)));
        }
    }
    lobes
}

/// One row of a `material_bsdf_<kind>` block (columns in docs/scene-format.md).
fn lobe(kind: &str, row: &[f32]) -> Option<LobeDesc> {
    let rgb = |r, g, b| Vec3::new(r, g, b);
    let (weight, color, textured, kind) = match (kind, row) {
        ("diffuse", &[w, r, g, b, roughness, t]) => (w, rgb(r, g, b), t, LobeKind::Diffuse { roughness }),
        ("glossy", &[w, r, g, b, roughness, t]) => (w, rgb(r, g, b), t, LobeKind::Glossy { roughness }),
        ("glass", &[w, r, g, b, roughness, ior, t]) => (w, rgb(r, g, b), t, LobeKind::Glass { roughness, ior }),
        ("refraction", &[w, r, g, b, roughness, ior, t]) => {
            (w, rgb(r, g, b), t, LobeKind::Refraction { roughness, ior })
        }
        ("transparent", &[w, r, g, b, t]) => (w, rgb(r, g, b), t, LobeKind::Transparent),
        ("emission", &[w, r, g, b, strength, t]) => (w, rgb(r, g, b), t, LobeKind::Emission { strength }),
        (
            "principled",
            &[w, r, g, b, metallic, roughness, ior, transmission, specular_ior_level, coat_weight, coat_roughness, coat_ior, er, eg, eb, emission_strength, alpha, t],
        ) => {
            let p = PrincipledDesc {
                metallic,
                roughness,
                ior,
                transmission,
                specular_ior_level,
                coat_weight,
                coat_roughness,
                coat_ior,
                emission: rgb(er, eg, eb),
                emission_strength,
                alpha,
            };
            (w, rgb(r, g, b), t, LobeKind::Principled(p))
        }
        _ => return None,
    };
    Some(LobeDesc {
        weight,
        color,
        textured: textured != 0.0,
        kind,
    })
}

/// `motion_blur 1` with `matrix_t0`, `matrix_t1` and optionally the `matrix_steps` between
/// them (row-major, in time order); the matrices alone do not make an object move.
fn motion(e: &mut Entry) -> Res<Option<Vec<Mat4>>> {
    let moving = e.flag("motion_blur", false);
    let t0 = e.matrix("matrix_t0");
    let t1 = e.matrix("matrix_t1");
    let between: Vec<Mat4> = e
        .rows("matrix_steps")
        .map(|(v, _)| {
            v.chunks_exact(16)
                .map(|r| Mat4::from_cols_slice(r).transpose())
                .collect()
        })
        .unwrap_or_default();
    match (moving, t0, t1) {
        (false, _, _) => Ok(None),
        (true, Some(a), Some(b)) => Ok(Some(std::iter::once(a).chain(between).chain([b]).collect())),
        (true, t0, _) => {
            let key = if t0.is_none() { "matrix_t0" } else { "matrix_t1" };
            let mut p = e.missing(key);
            p.message
                .push_str(" (`motion_blur 1` needs `matrix_t0` and `matrix_t1`)");
            Err(p)
        }
    }
}

fn plane_corners(e: &mut Entry) -> [Vec3; 4] {
    let mut corners = [Vec3::ZERO; 4];
    if let Some((v, _)) = e.rows("points") {
        corners
            .iter_mut()
            .zip(v.chunks_exact(3))
            .for_each(|(c, p)| *c = Vec3::from_slice(p));
    }
    corners
}

fn object(e: &mut Entry, kind: PrimitiveKind) -> Res<ObjectDesc> {
    Ok(ObjectDesc {
        span: e.span,
        name: e.name.clone(),
        kind,
        location: e.vec3("location", Vec3::ZERO),
        rotation: e.vec3("rotation", Vec3::ZERO),
        scale: e.vec3("scale", Vec3::ONE),
        matrix: e.matrix("matrix"),
        visible: e.flag("visible", true),
        motion: motion(e)?,
        material: material(e),
        face_uvs: face_uvs(e),
    })
}

/// `face_uvs 6`: per face (−X, +X, −Y, +Y, −Z, +Z) the UVs of its corners.
fn face_uvs(e: &mut Entry) -> Option<[[Vec2; 4]; 6]> {
    let (v, _) = e.rows("face_uvs")?;
    let mut faces = [[Vec2::ZERO; 4]; 6];
    for (face, row) in faces.iter_mut().zip(v.chunks_exact(8)) {
        for (corner, uv) in face.iter_mut().zip(row.chunks_exact(2)) {
            *corner = Vec2::new(uv[0], uv[1]);
        }
    }
    Some(faces)
}

fn mesh(e: &mut Entry) -> Res<MeshDesc> {
    let obj = e.text_at("obj");
    let vertices = e.rows("vertices");
    let normals = e.rows("normals");
    let uvs = e.rows("uvs");
    let faces = e.indices("faces");
    let data = match (obj, vertices) {
        (Some((path, obj_span)), None) => {
            let inline = [
                normals.map(|n| ("normals", n.1)),
                uvs.map(|u| ("uvs", u.1)),
                faces.map(|f| ("faces", f.2)),
            ];
            if let Some((key, span)) = inline.into_iter().flatten().min_by_key(|(_, s)| *s) {
                return Err(problem(
                    span,
                    format!("`{key}` cannot be combined with `obj` (line {})", obj_span.line),
                ));
            }
            MeshData::Obj { path }
        }
        (Some((_, obj_span)), Some((_, span))) => {
            return Err(problem(
                span,
                format!("`vertices` cannot be combined with `obj` (line {})", obj_span.line),
            ));
        }
        (None, None) => {
            return Err(problem(
                e.span,
                format!("missing required key `obj` or `vertices` for {}", e.title()),
            ));
        }
        (None, Some((positions, _))) => {
            let (triangles, spans, _) = faces.ok_or_else(|| e.missing("faces"))?;
            let n = positions.len() / 3;
            let per_vertex = |rows: Option<(Vec<f32>, Span)>, key: &str, width: usize| -> Res<Vec<f32>> {
                match rows {
                    Some((v, span)) if v.len() / width != n => Err(problem(
                        span,
                        format!(
                            "expected {} (one per vertex), found {}",
                            count_of(n, key),
                            v.len() / width
                        ),
                    )),
                    Some((v, _)) => Ok(v),
                    None => Ok(Vec::new()),
                }
            };
            let normals = per_vertex(normals, "normal", 3)?;
            let uvs = per_vertex(uvs, "uv", 2)?;
            if let Some((&i, &span)) = triangles.iter().zip(&spans).find(|(&i, _)| i as usize >= n) {
                return Err(problem(
                    span,
                    format!(
                        "vertex index {i} is out of range: {} has {} (indices start at 0)",
                        e.title(),
                        count_of(n, "vertex")
                    ),
                ));
            }
            MeshData::Inline {
                positions: positions.chunks_exact(3).map(Vec3::from_slice).collect(),
                normals: normals.chunks_exact(3).map(Vec3::from_slice).collect(),
                uvs: uvs.chunks_exact(2).map(Vec2::from_slice).collect(),
                triangles: triangles.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
            }
        }
    };
    Ok(MeshDesc {
        span: e.span,
        name: e.name.clone(),
        data,
        matrix: e.matrix("matrix").unwrap_or(Mat4::IDENTITY),
        visible: e.flag("visible", true),
        motion: motion(e)?,
        material: material(e),
    })
}

#[cfg(test)]
// The expected values are written as the seed files write them.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    const SEED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/scenes/seed-ascii");

    fn parse(src: &str) -> Result<Parsed, SceneError> {
        parse_str(src, Path::new("t.txt"))
    }

    /// The first error of `src`, displayed.
    fn err(src: &str) -> String {
        match parse(src) {
            Ok(_) => panic!("expected an error for:\n{src}"),
            Err(e) => e.to_string(),
        }
    }

    fn ok(src: &str) -> Parsed {
        parse(src).unwrap_or_else(|e| panic!("{e}"))
    }

    fn warnings(src: &str) -> Vec<String> {
        ok(src).warnings.iter().map(|w| w.to_string()).collect()
    }

    /// A valid camera section (5 lines) to put in front of the line under test.
    const CAM: &str = "CAMERAS 1\nname Cam\nlocation 0 0 0\ngaze 0 1 0\nup 0 0 1\n";

    fn sphere_with(line: &str) -> String {
        format!("SPHERES 1\nname S\n{line}\n")
    }

    fn seed(name: &str) -> Parsed {
        let path = PathBuf::from(SEED).join(name);
        load(&path).unwrap_or_else(|e| panic!("{e}"))
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-6
    }

    // ---- Values ----

    #[test]
    fn wrong_count_of_numbers_points_at_key_or_first_surplus_value() {
        assert_eq!(
            err(&sphere_with("location 1 2")),
            "t.txt:3:1: error: expected 3 numbers after `location`, found 2"
        );
        assert_eq!(
            err(&sphere_with("location 1 2 3 4")),
            "t.txt:3:16: error: expected 3 numbers after `location`, found 4"
        );
        assert_eq!(
            err(&sphere_with("material_shininess")),
            "t.txt:3:1: error: expected 1 number after `material_shininess`, found 0"
        );
    }

    #[test]
    fn not_a_number() {
        assert_eq!(
            err(&sphere_with("location 1 abc 3")),
            "t.txt:3:12: error: expected a number, found `abc`"
        );
        assert_eq!(
            err(&sphere_with("scale 1 2 3,")),
            "t.txt:3:11: error: expected a number, found `3,`"
        );
    }

    #[test]
    fn nan_infinity_and_out_of_range() {
        assert_eq!(
            err(&sphere_with("location nan 0 0")),
            "t.txt:3:10: error: expected a finite number, found `nan`"
        );
        assert_eq!(
            err(&sphere_with("location 0 -inf 0")),
            "t.txt:3:12: error: expected a finite number, found `-inf`"
        );
        assert_eq!(
            err(&sphere_with("location 0 0 1e39")),
            "t.txt:3:14: error: number `1e39` is out of range (the largest is about 3.4e38)"
        );
        assert_eq!(
            err(&sphere_with("scale -1e400 1 1")),
            "t.txt:3:7: error: number `-1e400` is out of range (the largest is about 3.4e38)"
        );
        // Underflow is not an error: the value is zero.
        let p = ok(&sphere_with("location 1e-50 0 0"));
        assert_eq!(p.desc.objects[0].location, Vec3::ZERO);
    }

    #[test]
    fn integers() {
        let res = |v: &str| err(&CAM.replace("up 0 0 1\n", &format!("up 0 0 1\nresolution {v}\n")));
        assert_eq!(
            res("1920.5 1080"),
            "t.txt:6:12: error: expected a non-negative integer, found `1920.5`"
        );
        assert_eq!(
            res("-1 1080"),
            "t.txt:6:12: error: expected a non-negative integer, found `-1`"
        );
        assert_eq!(
            res("1920"),
            "t.txt:6:1: error: expected 2 integers after `resolution`, found 1"
        );
        assert_eq!(
            res("99999999999 1"),
            "t.txt:6:12: error: integer `99999999999` is out of range"
        );
        assert_eq!(
            res("0 1080"),
            "t.txt:6:1: error: expected a resolution of at least 1 1, found `0 1080`"
        );
        assert_eq!(
            err("SCENE_SETTINGS\nframe_current 1.5\n"),
            "t.txt:2:15: error: expected an integer, found `1.5`"
        );
        assert_eq!(
            err("SCENE_SETTINGS\nframe_end 3000000000\n"),
            "t.txt:2:11: error: integer `3000000000` is out of range"
        );
        assert_eq!(ok("SCENE_SETTINGS\nframe_current -5\n").desc.settings.frame_current, -5);
    }

    #[test]
    fn booleans_and_words() {
        assert_eq!(
            err(&sphere_with("visible 2")),
            "t.txt:3:9: error: expected 0 or 1, found `2`"
        );
        assert_eq!(
            err(&sphere_with("visible")),
            "t.txt:3:1: error: expected 0 or 1 after `visible`, found 0"
        );
        let light = |l: &str| format!("LIGHTS 1\nname L\nlocation 0 0 0\nintensity 1\n{l}\n");
        assert_eq!(
            err(&light("light_type LAMP")),
            "t.txt:5:12: error: expected one of POINT, SUN, SPOT, AREA after `light_type`, found `LAMP`"
        );
        assert_eq!(
            err(&light("light_type SPOT AREA")),
            "t.txt:5:17: error: expected 1 word after `light_type`, found 2"
        );
    }

    #[test]
    fn empty_text_is_an_error() {
        assert_eq!(
            err("SPHERES 1\nname   \n"),
            "t.txt:2:1: error: expected text after `name`, found end of line"
        );
        assert_eq!(
            err(&sphere_with("material_texture ")),
            "t.txt:3:1: error: expected text after `material_texture`, found end of line"
        );
        let p = ok(&sphere_with("material_texture  my textures/wood 1.png  "));
        assert_eq!(
            p.desc.objects[0].material.texture.as_deref(),
            Some("my textures/wood 1.png")
        );
    }

    // ---- Structure ----

    #[test]
    fn section_count_mismatch_is_reported_at_the_header() {
        let two = CAM.replace("CAMERAS 1", "CAMERAS 2");
        assert_eq!(err(&two), "t.txt:1:1: error: CAMERAS declares 2 entries but 1 follows");
        assert_eq!(
            err("SPHERES 1\n"),
            "t.txt:1:1: error: SPHERES declares 1 entry but 0 follow"
        );
        assert_eq!(
            err("SPHERES 0\nname A\nname B\n"),
            "t.txt:1:1: error: SPHERES declares 0 entries but 2 follow"
        );
        assert_eq!(
            err("SPHERES\n"),
            "t.txt:1:1: error: expected 1 integer after `SPHERES`, found 0"
        );
        assert_eq!(
            err("SPHERES -1\n"),
            "t.txt:1:9: error: expected a non-negative integer, found `-1`"
        );
        assert_eq!(
            err("SCENE_SETTINGS 1\n"),
            "t.txt:1:16: error: expected nothing after `SCENE_SETTINGS`, found `1`"
        );
    }

    #[test]
    fn unknown_section() {
        assert_eq!(
            err("SPHERES 0\nWIDGETS 2\nname W\nsize 3\nCONES 0\n"),
            "t.txt:2:1: error: unknown section `WIDGETS`; the sections are SCENE_SETTINGS, CAMERAS, LIGHTS, SPHERES, CUBES, PLANES, TORUSES, CYLINDERS, CONES, MESHES"
        );
        // Its body is skipped, so that error is the only one.
        let e = parse("SPHERES 0\nWIDGETS 2\nname W\nsize 3\nCONES 0\n")
            .err()
            .map(|e| e.more.len());
        assert_eq!(e, Some(0));
    }

    #[test]
    fn key_outside_an_entry() {
        assert_eq!(
            err("SPHERES 1\nlocation 0 0 0\nname S\n"),
            "t.txt:2:1: error: `location` comes before the first `name` of SPHERES: each entry starts with its `name` line"
        );
        assert_eq!(
            err("location 0 0 0\nSPHERES 0\n"),
            "t.txt:1:1: error: key `location` is outside a section: the file must start with a section header such as `SCENE_SETTINGS`"
        );
        assert_eq!(err("1 2 3\n"), "t.txt:1:1: error: expected a section header, found `1`");
        assert_eq!(
            err(&sphere_with("0.5 0.5 0.5")),
            "t.txt:3:1: error: expected a key, found `0.5`"
        );
    }

    #[test]
    fn missing_required_key_is_reported_at_the_name_line() {
        let no_gaze = CAM.replace("gaze 0 1 0\n", "");
        assert_eq!(
            err(&no_gaze),
            "t.txt:2:1: error: missing required key `gaze` for camera `Cam`"
        );
        assert_eq!(
            err("LIGHTS 1\nname L\nlocation 0 0 0\n"),
            "t.txt:2:1: error: missing required key `intensity` for light `L`"
        );
        assert_eq!(
            err("PLANES 1\nname P\nvisible 1\n"),
            "t.txt:2:1: error: missing required key `points` for plane `P`"
        );
    }

    #[test]
    fn duplicate_section() {
        assert_eq!(
            err("SPHERES 0\nCUBES 0\nSPHERES 0\n"),
            "t.txt:3:1: error: duplicate section `SPHERES` (first at line 1)"
        );
    }

    #[test]
    fn format_line() {
        assert_eq!(
            ok("FORMAT raytracer 1\nSPHERES 0\n").desc.dialect,
            Dialect::Raytracer(1)
        );
        assert_eq!(ok("SPHERES 0\n").desc.dialect, Dialect::Seed);
        assert_eq!(
            err("FORMAT raytracer 2\nSPHERES 0\n"),
            "t.txt:1:18: error: unsupported format version 2: this program reads `FORMAT raytracer 1`"
        );
        assert_eq!(
            err("FORMAT raytracer 0\n"),
            "t.txt:1:18: error: unsupported format version 0: this program reads `FORMAT raytracer 1`"
        );
        assert_eq!(
            err("FORMAT povray 1\n"),
            "t.txt:1:8: error: expected `raytracer` after `FORMAT`, found `povray`"
        );
        assert_eq!(
            err("FORMAT raytracer\n"),
            "t.txt:1:1: error: expected a version number after `FORMAT raytracer`, found end of line"
        );
        assert_eq!(
            err("FORMAT raytracer 1.5\n"),
            "t.txt:1:18: error: expected a non-negative integer, found `1.5`"
        );
        assert_eq!(
            err("SPHERES 0\nFORMAT raytracer 1\n"),
            "t.txt:2:1: error: `FORMAT` must be the first line of the file"
        );
        // A comment or blank line may come first.
        assert_eq!(
            ok("# exported\n\nFORMAT raytracer 1\n").desc.dialect,
            Dialect::Raytracer(1)
        );
    }

    #[test]
    fn unknown_key_is_a_warning_and_skipped_with_its_rows() {
        let src = sphere_with("sheen 0.5\nlocation 1 2 3\ntangents 2\n1 0 0\n0 1 0\nscale 2 2 2");
        assert_eq!(
            warnings(&src),
            [
                "t.txt:3:1: warning: unknown key `sheen` in SPHERES; it is ignored",
                "t.txt:5:1: warning: unknown key `tangents` in SPHERES; it is ignored"
            ]
        );
        let o = &ok(&src).desc.objects[0];
        assert_eq!((o.location, o.scale), (Vec3::new(1.0, 2.0, 3.0), Vec3::splat(2.0)));
    }

    #[test]
    fn repeated_key_is_a_warning_and_the_last_wins() {
        let src = sphere_with("location 1 1 1\nlocation 2 2 2");
        assert_eq!(warnings(&src), ["t.txt:4:1: warning: `location` is given twice for sphere `S` (first at line 3); the last value is used"]);
        assert_eq!(ok(&src).desc.objects[0].location, Vec3::splat(2.0));
        // `translation` and `location` are the same key in CUBES.
        let cube = "CUBES 1\nname C\ntranslation 1 1 1\nlocation 3 3 3\n";
        assert_eq!(ok(cube).desc.objects[0].location, Vec3::splat(3.0));
        assert_eq!(ok(cube).warnings.len(), 1);
    }

    #[test]
    fn several_errors_are_collected_in_file_order() {
        let src = "SPHERES 3\nname A\nlocation 1 2\nname B\nvisible 7\nname C\nscale x 1 1\n";
        let e = parse(src).expect_err("three errors");
        let all: Vec<String> = e.all().map(|e| e.to_string()).collect();
        assert_eq!(
            all,
            [
                "t.txt:3:1: error: expected 3 numbers after `location`, found 2",
                "t.txt:5:9: error: expected 0 or 1, found `7`",
                "t.txt:7:7: error: expected a number, found `x`",
            ]
        );
        let many = "SPHERES 0\n".to_string() + &"1 2 3\nFOO\n".repeat(100);
        assert_eq!(parse(&many).err().map(|e| e.more.len() + 1), Some(MAX_ERRORS));
    }

    // ---- Cameras, lights, objects ----

    #[test]
    fn camera_frame_is_orthonormalised() {
        let p = ok(&CAM.replace("gaze 0 1 0", "gaze 0 2 0").replace("up 0 0 1", "up 0 1 1"));
        let c = &p.desc.cameras[0];
        assert!(close(c.gaze, Vec3::Y) && close(c.up, Vec3::Z), "{c:?}");
        let huge = ok(&CAM.replace("gaze 0 1 0", "gaze 3e38 3e38 0"));
        assert!(close(huge.desc.cameras[0].gaze, Vec3::new(1.0, 1.0, 0.0).normalize()));
        assert_eq!(
            err(&CAM.replace("gaze 0 1 0", "gaze 0 0 0")),
            "t.txt:4:1: error: `gaze` is the zero vector"
        );
        assert_eq!(
            err(&CAM.replace("up 0 0 1", "up 0 -3 0")),
            "t.txt:5:1: error: `up` is parallel to `gaze`"
        );
        assert_eq!(
            err(&CAM.replace("up 0 0 1", "up 0 0 0")),
            "t.txt:5:1: error: `up` is the zero vector"
        );
    }

    #[test]
    fn camera_defaults() {
        let c = ok(CAM).desc.cameras.remove(0);
        assert_eq!((c.name.as_str(), c.span), ("Cam", Span { line: 2, col: 1 }));
        assert_eq!(
            (c.focal_mm, c.sensor_mm, c.sensor_fit, c.shift),
            (50.0, (36.0, 24.0), SensorFit::Auto, (0.0, 0.0))
        );
        assert_eq!((c.resolution, c.clip_start, c.clip_end), ((1920, 1080), 0.1, 100.0));
        assert_eq!(
            (c.dof_enabled, c.focus_distance, c.aperture_fstop, c.aperture_blades),
            (false, 10.0, 2.8, 0)
        );
        assert_eq!(c.camera_type, "PERSP");
    }

    #[test]
    fn invisible_objects_are_kept() {
        let o = &ok(&sphere_with("visible 0")).desc.objects[0];
        assert!(!o.visible);
    }

    #[test]
    fn primitive_parameters_and_defaults() {
        let src = "TORUSES 2\nname T\nname U\nmajor_radius 2\nminor_radius 0.5\n\
                   CYLINDERS 1\nname Cy\nCONES 1\nname Co\nradius 0.5\ndepth 3\n";
        let kinds: Vec<PrimitiveKind> = ok(src).desc.objects.iter().map(|o| o.kind).collect();
        assert_eq!(
            kinds,
            [
                PrimitiveKind::Torus {
                    major_radius: 1.0,
                    minor_radius: 0.25
                },
                PrimitiveKind::Torus {
                    major_radius: 2.0,
                    minor_radius: 0.5
                },
                PrimitiveKind::Cylinder {
                    radius: 1.0,
                    depth: 2.0
                },
                PrimitiveKind::Cone {
                    radius: 0.5,
                    depth: 3.0
                },
            ]
        );
        let s = &ok("SPHERES 1\nname S\n").desc.objects[0];
        assert_eq!(
            (s.location, s.rotation, s.scale, s.visible, s.matrix, s.motion.clone()),
            (Vec3::ZERO, Vec3::ZERO, Vec3::ONE, true, None, None)
        );
        assert_eq!(s.material, MaterialDesc::default());
    }

    #[test]
    fn plane_points() {
        let plane = |pts: &str| format!("PLANES 1\nname P\npoints {pts}\n");
        assert_eq!(
            err(&plane("3\n0 0 0\n1 0 0\n0 1 0")),
            "t.txt:3:8: error: expected `points 4`, found `points 3`"
        );
        assert_eq!(
            err(&plane("4\n0 0 0\n1 0 0\nvisible 1")),
            "t.txt:3:1: error: expected 4 lines of 3 numbers after `points 4`, found 2"
        );
        assert_eq!(
            err(&plane("4\n0 0 0\n1 0\n0 1 0\n1 1 0")),
            "t.txt:5:1: error: expected 3 numbers on each line after `points 4`, found 2"
        );
        assert_eq!(
            err(&plane("4\n0 0 0\n1 0 0 9\n0 1 0\n1 1 0")),
            "t.txt:5:7: error: expected 3 numbers on each line after `points 4`, found 4"
        );
        assert_eq!(
            err(&plane("4\n0 0 0\n1 0 0\n0 nan 0\n1 1 0")),
            "t.txt:6:3: error: expected a finite number, found `nan`"
        );
    }

    #[test]
    fn lights() {
        let light = |extra: &str| {
            ok(&format!("LIGHTS 1\nname L\nlocation 1 2 3\nintensity 100\n{extra}"))
                .desc
                .lights
                .remove(0)
        };
        let p = light("");
        assert_eq!(
            (p.kind.clone(), p.power, p.color, p.cast_shadows, p.soft_size),
            (LightKind::Point, 100.0, Vec3::ONE, true, 0.0)
        );
        assert_eq!(
            (p.location, p.direction, p.matrix),
            (Vec3::new(1.0, 2.0, 3.0), Vec3::NEG_Z, None)
        );
        assert_eq!((p.exposure, p.use_soft_falloff, p.visible_camera), (0.0, true, false));
        let sun = light("light_type SUN\nangle 0.1\ndirection 0 0 -2\nshadow_soft_size 0.5\n");
        assert_eq!(
            (sun.kind, sun.soft_size, sun.angle, sun.direction),
            (LightKind::Sun, 0.1, 0.1, Vec3::NEG_Z)
        );
        let disk = light("light_type AREA\narea_shape DISK\narea_size 2\narea_size_y 5\n");
        assert_eq!(
            disk.kind,
            LightKind::Area {
                shape: AreaShape::Disk,
                size: (2.0, 2.0)
            }
        );
        assert_eq!(
            err("LIGHTS 1\nname L\nlocation 1 2 3\nintensity 100\ndirection 0 0 0\n"),
            "t.txt:5:1: error: `direction` is the zero vector"
        );
    }

    #[test]
    fn matrices_are_row_major_in_the_file() {
        let src = sphere_with("matrix\n1 0 0 5\n0 2 0 6\n0 0 3 7\n0 0 0 1");
        let m = ok(&src).desc.objects[0].matrix.expect("a matrix");
        assert_eq!(m.transform_point3(Vec3::ZERO), Vec3::new(5.0, 6.0, 7.0));
        assert_eq!(m.transform_vector3(Vec3::ONE), Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(
            err(&sphere_with("matrix 1\n")),
            "t.txt:3:8: error: expected nothing after `matrix` (its 4 rows follow on the next lines), found `1`"
        );
        assert_eq!(
            err(&sphere_with("matrix\n1 0 0 5\n0 2 0 6\nvisible 1")),
            "t.txt:3:1: error: expected 4 lines of 4 numbers after `matrix`, found 2"
        );
        assert_eq!(
            err(&sphere_with("matrix\n1 0 0 5\n0 2 0\n")),
            "t.txt:5:1: error: expected 4 numbers on each line after `matrix`, found 3"
        );
    }

    #[test]
    fn motion_blur_needs_both_matrices() {
        let m = "\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1";
        assert_eq!(
            err(&sphere_with(&format!("motion_blur 1\nmatrix_t0{m}"))),
            "t.txt:2:1: error: missing required key `matrix_t1` for sphere `S` (`motion_blur 1` needs `matrix_t0` and `matrix_t1`)"
        );
        let still = ok(&sphere_with(&format!("motion_blur 0\nmatrix_t0{m}\nmatrix_t1{m}")));
        assert_eq!(still.desc.objects[0].motion, None);
    }

    // ---- Meshes ----

    const MESH: &str = "MESHES 1\nname M\nvertices 3\n0 0 0\n1 0 0\n0 1 0\nfaces 1\n0 1 2\n";

    #[test]
    fn mesh_face_index_out_of_range() {
        assert_eq!(
            err(&MESH.replace("0 1 2", "0 1 3")),
            "t.txt:8:5: error: vertex index 3 is out of range: mesh `M` has 3 vertices (indices start at 0)"
        );
        assert_eq!(
            err(&MESH.replace("0 1 2", "0 -1 2")),
            "t.txt:8:3: error: expected a non-negative integer, found `-1`"
        );
        assert_eq!(
            err(&MESH.replace("0 1 2", "0 1.5 2")),
            "t.txt:8:3: error: expected a non-negative integer, found `1.5`"
        );
    }

    #[test]
    fn mesh_data_must_be_consistent() {
        assert_eq!(
            err(&format!("{MESH}normals 2\n0 0 1\n0 0 1\n")),
            "t.txt:9:1: error: expected 3 normals (one per vertex), found 2"
        );
        assert_eq!(
            err(&format!("{MESH}obj a.obj\n")),
            "t.txt:3:1: error: `vertices` cannot be combined with `obj` (line 9)"
        );
        assert_eq!(
            err("MESHES 1\nname M\nobj a.obj\nfaces 0\n"),
            "t.txt:4:1: error: `faces` cannot be combined with `obj` (line 3)"
        );
        assert_eq!(
            err("MESHES 1\nname M\nvisible 1\n"),
            "t.txt:2:1: error: missing required key `obj` or `vertices` for mesh `M`"
        );
        assert_eq!(
            err("MESHES 1\nname M\nvertices 1\n0 0 0\n"),
            "t.txt:2:1: error: missing required key `faces` for mesh `M`"
        );
        let obj = ok("MESHES 1\nname M\nobj meshes/bunny 2.obj\n").desc.meshes.remove(0);
        assert_eq!(
            obj.data,
            MeshData::Obj {
                path: "meshes/bunny 2.obj".into()
            }
        );
        assert_eq!(obj.matrix, Mat4::IDENTITY);
    }

    #[test]
    fn huge_row_counts_do_not_allocate_ahead() {
        assert_eq!(
            err("MESHES 1\nname M\nvertices 4000000000\n0 0 0\n"),
            "t.txt:3:1: error: expected 4000000000 lines of 3 numbers after `vertices 4000000000`, found 1"
        );
    }

    // ---- Whole files ----

    #[test]
    fn settings_and_extensions() {
        let src = "SCENE_SETTINGS\nbackground_color 0.1 0.2 0.3\nmax_bounces 3\nview_transform Standard\nlook AgX - High Contrast\n\
                   exposure -1\ngamma 2.2\nsamples 256\nclamp_direct 0\nclamp_indirect 5\nfilter_width 2\nblur_glossy 0.5\n\
                   caustics_reflective 0\ncaustics_refractive 1\nmotion_blur 1\nmotion_blur_shutter 0.25\nfilm_exposure 2\ntransparent_bounces 4\ndither_intensity 0.5\n";
        let p = ok(src);
        assert!(p.warnings.is_empty(), "{:?}", p.warnings);
        let s = p.desc.settings;
        assert_eq!(
            (s.background_color, s.max_bounces, s.diffuse_bounces),
            (Vec3::new(0.1, 0.2, 0.3), 3, 4)
        );
        assert_eq!(
            (s.view_transform.as_deref(), s.look.as_deref()),
            (Some("Standard"), Some("AgX - High Contrast"))
        );
        assert_eq!(
            (
                s.exposure,
                s.gamma,
                s.samples.unwrap_or(0),
                s.clamp_direct,
                s.clamp_indirect
            ),
            (-1.0, 2.2, 256, 0.0, 5.0)
        );
        assert_eq!(
            (
                s.filter_width,
                s.blur_glossy,
                s.caustics_reflective,
                s.caustics_refractive
            ),
            (2.0, 0.5, false, true)
        );
        assert_eq!(
            (
                s.motion_blur,
                s.motion_blur_shutter,
                s.film_exposure,
                s.transparent_bounces
            ),
            (true, 0.25, 2.0, 4)
        );
        assert_eq!(s.dither, 0.5);
        assert_eq!(ok("").desc.settings, SettingsDesc::default());
        assert_eq!(SettingsDesc::default().dither, 1.0, "Blender's default");
    }

    #[test]
    fn raytracer_dialect_round_trip() {
        let src = "\
FORMAT raytracer 1
# written by hand
SCENE_SETTINGS
samples 16
motion_blur 1

CAMERAS 1
name Main Camera
location 0 -5 1
gaze 0 1 0
up 0 0 1
sensor_fit VERTICAL
shift 0.1 -0.2
resolution 640 480
camera_type PERSP
LIGHTS 3
name Spot
location 0 0 4
intensity 1000
light_type SPOT
spot_size 0.5
spot_blend 0.3
direction 0 0 -1
shadow_soft_size 0.05
name Area
location 1 1 3
intensity 200.5
color 1 0.9 0.8
light_type AREA
area_shape RECTANGLE
area_size 2
area_size_y 0.5
matrix
1 0 0 1
0 1 0 1
0 0 1 3
0 0 0 1
exposure 1.5
visible_camera 1
use_soft_falloff 0
name Sun
location 0 0 10
intensity 3
light_type SUN
angle 0.02
direction 1 0 -1
cast_shadows 0
SPHERES 1
name Ball
location 0 0 1
motion_blur 1
matrix_t0
1 0 0 0
0 1 0 0
0 0 1 1
0 0 0 1
matrix_t1
1 0 0 0.5
0 1 0 0
0 0 1 1
0 0 0 1
material_emission 1 0.5 0
material_emission_strength 4
material_texture tex 1.png
MESHES 1
name Tri
matrix
2 0 0 0
0 2 0 0
0 0 2 0
0 0 0 1
vertices 3
0 0 0
1 0 0
0 1 0
normals 3
0 0 1
0 0 1
0 0 1
uvs 3
0 0
1 0
0 1
faces 1
0 1 2
material_diffuse 0.1 0.2 0.3
material_bump_map bump.png
material_bump_strength 0.5
";
        let p = parse_str(src, Path::new("dir/scene.txt")).unwrap_or_else(|e| panic!("{e}"));
        assert!(p.warnings.is_empty(), "{:?}", p.warnings);
        let d = p.desc;
        assert_eq!(
            (d.source.as_path(), d.dialect),
            (Path::new("dir/scene.txt"), Dialect::Raytracer(1))
        );
        assert_eq!((d.settings.samples, d.settings.motion_blur), (Some(16), true));

        let c = &d.cameras[0];
        assert_eq!(
            (c.name.as_str(), c.span.line, c.sensor_fit, c.shift, c.resolution),
            ("Main Camera", 8, SensorFit::Vertical, (0.1, -0.2), (640, 480))
        );

        let [spot, area, sun] = [&d.lights[0], &d.lights[1], &d.lights[2]];
        assert_eq!(
            (spot.kind.clone(), spot.soft_size, spot.direction),
            (LightKind::Spot { size: 0.5, blend: 0.3 }, 0.05, Vec3::NEG_Z)
        );
        assert_eq!(
            area.kind,
            LightKind::Area {
                shape: AreaShape::Rectangle,
                size: (2.0, 0.5)
            }
        );
        assert_eq!(
            (
                area.power,
                area.color,
                area.exposure,
                area.visible_camera,
                area.use_soft_falloff
            ),
            (200.5, Vec3::new(1.0, 0.9, 0.8), 1.5, true, false)
        );
        assert_eq!(
            area.matrix.map(|m| m.transform_point3(Vec3::ZERO)),
            Some(Vec3::new(1.0, 1.0, 3.0))
        );
        assert_eq!(
            (sun.kind.clone(), sun.soft_size, sun.cast_shadows),
            (LightKind::Sun, 0.02, false)
        );
        assert!(close(sun.direction, Vec3::new(1.0, 0.0, -1.0).normalize()));

        let ball = &d.objects[0];
        let steps = ball.motion.clone().expect("moving");
        let (t0, t1) = (steps[0], steps[1]);
        assert_eq!(steps.len(), 2);
        assert_eq!(
            (t0.transform_point3(Vec3::ZERO), t1.transform_point3(Vec3::ZERO)),
            (Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.5, 0.0, 1.0))
        );
        assert_eq!(
            (ball.material.emission, ball.material.emission_strength),
            (Vec3::new(1.0, 0.5, 0.0), 4.0)
        );
        assert_eq!(ball.material.texture.as_deref(), Some("tex 1.png"));

        let tri = &d.meshes[0];
        assert_eq!(
            (tri.name.as_str(), tri.span, tri.visible, tri.motion.clone()),
            ("Tri", Span { line: 66, col: 1 }, true, None)
        );
        assert_eq!(tri.matrix, Mat4::from_scale(Vec3::splat(2.0)));
        assert_eq!(
            tri.data,
            MeshData::Inline {
                positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
                normals: vec![Vec3::Z; 3],
                uvs: vec![Vec2::ZERO, Vec2::X, Vec2::Y],
                triangles: vec![[0, 1, 2]],
            }
        );
        assert_eq!(
            (
                tri.material.diffuse,
                tri.material.bump_map.as_deref(),
                tri.material.bump_strength
            ),
            (Vec3::new(0.1, 0.2, 0.3), Some("bump.png"), 0.5)
        );
    }

    #[test]
    fn exporter_material_keys() {
        let src = sphere_with(
            "material_name Red Paint.001\n\
             material_bsdf_diffuse 2\n0.5 1 0 0 0.1 0\n0.25 1 1 1 0 1\n\
             material_bsdf_principled 1\n1 0.1 0.2 0.3 0.9 0.4 1.5 0 0.5 0.2 0.03 1.5 1 1 0 2 1 0\n\
             material_bsdf_glass 1\n0.25 1 1 1 0 1.45 0\n\
             material_bsdf_emission 0\n\
             material_texture_tint 0.8 0.3 0.1\nmaterial_texture_extension CLIP\nmaterial_texture_coordinates GENERATED\n\
             material_texture_interpolation Closest\nmaterial_texture_mapping_scale 2 2 2\n\
             material_checker_color1 1 0 0\nmaterial_bump_distance 0.1\nmaterial_bump_invert 1\nmaterial_bump_colorspace Non-Color",
        );
        let p = ok(&src);
        assert!(p.warnings.is_empty(), "{:?}", p.warnings);
        let m = &p.desc.objects[0].material;
        let kinds: Vec<(f32, LobeKind, bool)> =
            m.lobes.iter().map(|l| (l.weight, l.kind.clone(), l.textured)).collect();
        let principled = PrincipledDesc {
            metallic: 0.9,
            roughness: 0.4,
            ior: 1.5,
            transmission: 0.0,
            specular_ior_level: 0.5,
            coat_weight: 0.2,
            coat_roughness: 0.03,
            coat_ior: 1.5,
            emission: Vec3::new(1.0, 1.0, 0.0),
            emission_strength: 2.0,
            alpha: 1.0,
        };
        // Kind by kind in the exporter's order, whatever the order in the file.
        assert_eq!(
            kinds,
            [
                (0.5, LobeKind::Diffuse { roughness: 0.1 }, false),
                (0.25, LobeKind::Diffuse { roughness: 0.0 }, true),
                (
                    0.25,
                    LobeKind::Glass {
                        roughness: 0.0,
                        ior: 1.45
                    },
                    false
                ),
                (1.0, LobeKind::Principled(principled), false),
            ]
        );
        assert_eq!(m.lobes[0].color, Vec3::X);
        assert_eq!(m.lobes[3].color, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(m.texture_tint, Vec3::new(0.8, 0.3, 0.1));
        assert_eq!(
            (m.texture_extension.as_deref(), m.texture_coordinates.as_deref()),
            (Some("CLIP"), Some("GENERATED"))
        );
        assert_eq!(m.texture_mapping, Some((Vec3::ZERO, Vec3::ZERO, Vec3::splat(2.0))));
        assert_eq!(m.checker, Some((Vec3::X, Vec3::splat(0.2), 5.0)));
        assert_eq!((m.bump_distance, m.bump_invert), (0.1, true));
        let extra: Vec<(&str, &str)> = m.extra.iter().map(|(k, v)| (k.as_str(), v[0].as_str())).collect();
        assert_eq!(
            extra,
            [
                ("material_name", "Red Paint.001"),
                ("material_texture_interpolation", "Closest"),
                ("material_bump_colorspace", "Non-Color"),
            ]
        );
        assert_eq!(
            err(&sphere_with("material_bsdf_glossy 1\n1 1 1 1 0.5")),
            "t.txt:4:1: error: expected 6 numbers on each line after `material_bsdf_glossy 1`, found 5"
        );
        // Without the exporter's keys: no lobes, no texture options.
        let plain = &ok(&sphere_with("material_diffuse 1 1 1")).desc.objects[0].material;
        assert!(plain.lobes.is_empty() && plain.checker.is_none() && plain.texture_mapping.is_none());
    }

    #[test]
    fn exporter_settings_and_light_keys() {
        let src = "SCENE_SETTINGS\nmotion_blur_position START\nLIGHTS 1\nname L\nlocation 0 0 0\nintensity 1\n";
        let p = ok(src);
        assert_eq!(
            p.desc.settings.extra,
            [("motion_blur_position".to_string(), vec!["START".to_string()])]
        );
        assert!(p.desc.lights[0].area_normalize);
        let off = ok(&format!("{src}area_normalize 0\n"));
        assert!(!off.desc.lights[0].area_normalize && off.warnings.is_empty());
    }

    #[test]
    fn every_schema_key_is_used_by_the_description() {
        // One entry per section with every key of the schema: nothing may be left unused.
        let sample = |k: &KeySpec| -> String {
            match k.kind {
                ValueKind::Numbers(n) => vec!["1"; n].join(" "),
                ValueKind::Integers(n) | ValueKind::Counts(n) => vec!["1"; n].join(" "),
                ValueKind::Bool => "1".into(),
                ValueKind::Word(choices) => choices.first().copied().unwrap_or("PERSP").into(),
                ValueKind::Text => "text".into(),
                ValueKind::Rows { width, count, .. } => {
                    let n = count.unwrap_or(1);
                    format!("{n}{}", format!("\n{}", vec!["0"; width].join(" ")).repeat(n))
                }
                ValueKind::Matrix => "\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1".into(),
            }
        };
        for section in Section::ALL {
            let mut src = section.header().to_string();
            if section.has_entries() {
                src.push_str(" 1\nname E");
            }
            for k in section.keys().filter(|k| k.name != "name" && k.alias_of.is_none()) {
                if section == Section::Meshes && k.name == "obj" {
                    continue;
                }
                src.push_str(&format!("\n{} {}", k.name, sample(k)));
            }
            // A camera needs an up that is not along the gaze.
            let src = if section == Section::Cameras {
                src.replace("up 1 1 1", "up 0 0 1")
            } else {
                src
            };
            let p = parse(&src).unwrap_or_else(|e| panic!("{e}\n{src}"));
            assert!(p.warnings.is_empty(), "{}: {:?}", section.header(), p.warnings);
        }
    }

    #[test]
    fn seed_def_scene() {
        let p = seed("def_scene.txt");
        assert!(p.warnings.is_empty(), "{:?}", p.warnings);
        let d = &p.desc;
        assert_eq!(d.dialect, Dialect::Seed);
        assert_eq!(
            (d.cameras.len(), d.lights.len(), d.objects.len(), d.meshes.len()),
            (1, 1, 3, 0)
        );
        let kinds: Vec<_> = d.objects.iter().map(|o| std::mem::discriminant(&o.kind)).collect();
        let want = [
            PrimitiveKind::Sphere,
            PrimitiveKind::Cube,
            PrimitiveKind::Plane {
                corners: [Vec3::ZERO; 4],
            },
        ];
        assert_eq!(kinds, want.iter().map(std::mem::discriminant).collect::<Vec<_>>());

        assert_eq!(d.settings.ambient_light, Vec3::splat(0.1));
        let c = &d.cameras[0];
        assert_eq!(
            (c.location, c.resolution, c.clip_end),
            (
                Vec3::new(7.358891487121582, -6.925790786743164, 4.958309173583984),
                (1920, 1080),
                100.0
            )
        );
        assert!((c.gaze.length() - 1.0).abs() < 1e-6 && c.gaze.dot(c.up).abs() < 1e-6);
        let l = &d.lights[0];
        assert_eq!(
            (l.name.as_str(), l.power, l.soft_size, l.span.line),
            ("Light", 51.0000114440918, 0.10000000149011612, 30)
        );
        let cube = &d.objects[1];
        assert_eq!(
            (cube.name.as_str(), cube.location),
            (
                "Cube",
                Vec3::new(0.24843302369117737, 0.3694864511489868, 0.8107300996780396)
            )
        );
        assert_eq!(
            cube.scale,
            Vec3::new(-0.2094457447528839, -0.09342926740646362, -0.28670254349708557)
        );
        let PrimitiveKind::Plane { corners } = d.objects[2].kind else {
            panic!("not a plane")
        };
        assert_eq!(corners[1], Vec3::new(-3.4864485263824463, 3.4864485263824463, 0.0));
        assert_eq!(d.objects[2].material.ambient, Vec3::splat(0.05));
    }

    #[test]
    fn seed_test1() {
        let d = seed("Test1.txt").desc;
        assert_eq!((d.cameras.len(), d.lights.len(), d.objects.len()), (1, 2, 21));
        let spheres = d.objects.iter().filter(|o| o.kind == PrimitiveKind::Sphere).count();
        assert_eq!(spheres, 20);
        assert!(matches!(d.objects[20].kind, PrimitiveKind::Plane { .. }));
        assert_eq!(d.lights[1].name, "Point.001");
        assert_eq!(d.objects[1].material.shininess, 96.43675205174536);
    }

    #[test]
    fn seed_test2() {
        let d = seed("Test2.txt").desc;
        let cubes = d.objects.iter().filter(|o| o.kind == PrimitiveKind::Cube).count();
        assert_eq!((cubes, d.objects.len()), (140, 141));
        assert!(matches!(d.objects[140].kind, PrimitiveKind::Plane { .. }));
        let c0 = &d.objects[0];
        assert_eq!(
            (c0.name.as_str(), c0.material.texture.as_deref(), c0.span.line),
            ("Cube_00", Some("tex2.jpg"), 46)
        );
        assert_eq!(
            c0.location,
            Vec3::new(0.5287643074989319, 0.6708042621612549, -0.08998827636241913)
        );
    }

    #[test]
    fn seed_test3() {
        let d = seed("Test3.txt").desc;
        assert_eq!((d.lights.len(), d.objects.len()), (4, 1));
        let s = &d.objects[0];
        assert_eq!(
            (s.name.as_str(), s.kind, s.material.bump_map.as_deref()),
            ("Textured_Sphere", PrimitiveKind::Sphere, Some("tex3.jpg"))
        );
        assert_eq!(s.material.bump_strength, 0.5416666865348816);
        assert_eq!(d.lights[1].location, Vec3::new(1.8369701465288538e-16, 3.0, 1.5));
        assert_eq!(d.cameras[0].clip_end, 1000.0);
    }

    #[test]
    fn load_reports_io_and_encoding_errors() {
        let missing = load(Path::new("/nonexistent/scene.txt")).expect_err("no file");
        assert!(missing.span.is_none());
        assert!(
            missing
                .to_string()
                .starts_with("/nonexistent/scene.txt: error: cannot read the scene file: "),
            "{missing}"
        );

        let dir = std::env::temp_dir().join(format!("raytracer-parse-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("latin1.txt");
        std::fs::write(&path, b"SPHERES 1\nname K\xfcbel\n").expect("write");
        let e = load(&path).expect_err("not UTF-8");
        assert_eq!(e.span, Some(Span { line: 2, col: 7 }));
        assert!(e.message.ends_with("(byte 0xfc)"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
