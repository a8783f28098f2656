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
    AreaShape, CameraDesc, DenoiseDesc, Dialect, Distribution, LightDesc, LightKind, LobeDesc, LobeKind, MaterialDesc,
    MeshColors, MeshData, MeshDesc, NodeLine, ObjectDesc, ObjectInfo, PrimitiveKind, PrincipledDesc, Projection,
    SceneDesc, SensorFit, SettingsDesc, Span, ThinFilmDesc, WorldDesc, WorldSampling,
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
    parse_bytes(&read(path)?, path)
}

/// The bytes of a scene file, for [`parse_bytes`] (a caller that also hashes them reads the
/// file once).
pub fn read(path: &Path) -> Result<Vec<u8>, SceneError> {
    std::fs::read(path).map_err(|e| SceneError::whole_file(path, format!("cannot read the scene file: {e}")))
}

/// Parses the bytes of the scene file at `path`, which must be UTF-8 text.
pub fn parse_bytes(bytes: &[u8], path: &Path) -> Result<Parsed, SceneError> {
    match std::str::from_utf8(bytes) {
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
    /// Lines of tokens with their locations.
    Lines(Vec<NodeLine>),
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

/// `0` or `1`.
fn boolean(key: &Token, values: &[Token]) -> Res<Value> {
    let t = single(key, values, "0 or 1")?;
    match t.text {
        "0" => Ok(Value::Bool(false)),
        "1" => Ok(Value::Bool(true)),
        _ => Err(problem(t.span, format!("expected 0 or 1, found `{}`", t.text))),
    }
}

/// One word, one of `choices` unless that list is empty.
fn word(key: &Token, values: &[Token], choices: &[&str]) -> Res<Value> {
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

    fn lines(&mut self, key: &str) -> Option<Vec<NodeLine>> {
        match self.take(key)? {
            Field {
                value: Value::Lines(v), ..
            } => Some(v),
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
        for p in resolve_instances(&mut self.desc.meshes) {
            self.error(p);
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

        if section.has_entries() {
            self.entries(section, line);
        } else {
            self.settings_block(section, line);
        }
    }

    /// A section without entries (its header, then key lines): one entry of all of them.
    fn settings_block(&mut self, section: Section, line: &Line<'a>) {
        let head = line.first();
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
    }

    /// A section of entries (`CAMERAS 2`, ...): each starts with its `name` line; the count
    /// in the header must match.
    fn entries(&mut self, section: Section, line: &Line<'a>) {
        let head = line.first();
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
            ValueKind::Bool => boolean(key, values),
            ValueKind::Word(choices) => word(key, values, choices),
            ValueKind::Text => text(line).map(Value::Text),
            ValueKind::Rows {
                width,
                integers,
                count: fixed,
            } => self.row_block(key, values, width, integers, fixed),
            ValueKind::Matrix => self.matrix(key, values),
            ValueKind::Lines => self.word_lines(key, values),
        }
    }

    /// `key n` and its n lines of tokens, each starting with a number (a node's index).
    fn word_lines(&mut self, key: &Token, values: &[Token]) -> Res<Value> {
        let n = count(single(key, values, "1 integer")?)? as usize;
        let mut lines = Vec::with_capacity(n);
        for i in 0..n {
            let Some(line) = self.lines.next_if(|l| !is_word(l.first().text)) else {
                let message = format!("expected {} after `{} {n}`, found {i}", count_of(n, "line"), key.text);
                return Err(problem(key.span, message));
            };
            lines.push(NodeLine {
                span: line.first().span,
                tokens: line.tokens.iter().map(|t| (t.text.to_string(), t.span)).collect(),
            });
        }
        Ok(Value::Lines(lines))
    }

    /// `key n` and its n lines of `width` values (non-negative integers when `integers`);
    /// `fixed`, when given, is the only n allowed.
    fn row_block(
        &mut self,
        key: &Token,
        values: &[Token],
        width: usize,
        integers: bool,
        fixed: Option<usize>,
    ) -> Res<Value> {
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

    /// `key` alone on its line, then 4 rows of 4 numbers (row-major in the file).
    fn matrix(&mut self, key: &Token, values: &[Token]) -> Res<Value> {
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

mod describe;
#[cfg(test)]
mod tests;

use describe::{camera, light, mesh, object, plane_corners, resolve_instances, settings};
