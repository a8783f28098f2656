//! The YAML of an OCIO config as a tree that keeps what OCIO needs and serde models lose:
//! each node's tag (`!<FileTransform>` names the kind of transform) and its line (for
//! errors that point into the config).

use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser, Tag};
use yaml_rust2::scanner::Marker;

/// One YAML node: a scalar, a sequence or a mapping (keys are scalars in OCIO configs).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Scalar(String),
    Seq(Vec<Node>),
    Map(Vec<(String, Node)>),
}

/// A node with its tag suffix (`FileTransform` for `!<FileTransform>`) and 1-based line.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub tag: Option<String>,
    pub line: usize,
    pub value: Value,
}

impl Node {
    /// The value under `key` of a mapping.
    pub fn get(&self, key: &str) -> Option<&Node> {
        match &self.value {
            Value::Map(entries) => entries.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    pub fn as_str(&self) -> Option<&str> {
        match &self.value {
            Value::Scalar(s) => Some(s),
            _ => None,
        }
    }

    pub fn as_seq(&self) -> &[Node] {
        match &self.value {
            Value::Seq(items) => items,
            _ => &[],
        }
    }
}

#[derive(Default)]
struct Builder {
    stack: Vec<Partial>,
    root: Option<Node>,
}

struct Partial {
    tag: Option<String>,
    line: usize,
    seq: Option<Vec<Node>>,
    map: Vec<(String, Node)>,
    pending_key: Option<String>,
}

fn tag_name(tag: Option<Tag>) -> Option<String> {
    tag.map(|t| t.suffix.trim_start_matches('<').trim_end_matches('>').to_string())
}

impl Builder {
    fn open(&mut self, tag: Option<Tag>, line: usize, seq: Option<Vec<Node>>) {
        self.stack.push(Partial {
            tag: tag_name(tag),
            line,
            seq,
            map: Vec::new(),
            pending_key: None,
        });
    }

    fn push_value(&mut self, node: Node) {
        let Some(top) = self.stack.last_mut() else {
            self.root = Some(node);
            return;
        };
        if let Some(seq) = &mut top.seq {
            seq.push(node);
        } else if let Some(key) = top.pending_key.take() {
            top.map.push((key, node));
        } else {
            // A mapping key: OCIO keys are plain scalars.
            top.pending_key = Some(match node.value {
                Value::Scalar(s) => s,
                _ => String::new(),
            });
        }
    }
}

impl MarkedEventReceiver for Builder {
    fn on_event(&mut self, ev: Event, mark: Marker) {
        let line = mark.line();
        match ev {
            Event::Scalar(s, _, _, tag) => self.push_value(Node {
                tag: tag_name(tag),
                line,
                value: Value::Scalar(s),
            }),
            Event::SequenceStart(_, tag) => self.open(tag, line, Some(Vec::new())),
            Event::MappingStart(_, tag) => self.open(tag, line, None),
            Event::SequenceEnd | Event::MappingEnd => {
                let p = self.stack.pop().expect("balanced events");
                let value = match p.seq {
                    Some(items) => Value::Seq(items),
                    None => Value::Map(p.map),
                };
                self.push_value(Node {
                    tag: p.tag,
                    line: p.line,
                    value,
                });
            }
            _ => {}
        }
    }
}

/// Parses a YAML document; the error is `line: message`.
pub fn parse(text: &str) -> Result<Node, (usize, String)> {
    let mut b = Builder::default();
    Parser::new_from_str(text)
        .load(&mut b, false)
        .map_err(|e| (e.marker().line(), e.info().to_string()))?;
    b.root.ok_or((1, "the file is empty".to_string()))
}
