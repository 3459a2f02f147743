//! The model files as an owned tree of elements, each knowing its file and line: what both
//! readers walk. MJCF's `<include file>` is expanded here (the included file's `<mujoco>`
//! children take the include's place, as MuJoCo assembles its document before parsing), and
//! the nesting is bounded as MuJoCo's XML reader bounds it, so that no file can exhaust the
//! stack.

use super::ImportError;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// An XML element: its tag, attributes in file order, child elements, and where it was read.
#[derive(Debug, Clone)]
pub struct Element {
    /// The tag.
    pub tag: String,
    /// The attributes, in the order written.
    pub attrs: Vec<(String, String)>,
    /// The child elements (text and comments dropped).
    pub children: Vec<Element>,
    /// The 1-based line of its start tag.
    pub line: u64,
    /// The file it was read from.
    pub file: Arc<Path>,
}

impl Element {
    /// The value of attribute `name`.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// Whether its tag is `tag`.
    pub fn is(&self, tag: &str) -> bool {
        self.tag == tag
    }

    /// `<tag name="…">` for messages (a long name elided).
    pub fn describe(&self) -> String {
        match self.attr("name") {
            Some(n) => format!("<{} name=\"{}\">", self.tag, elide(n)),
            None => format!("<{}>", self.tag),
        }
    }

    /// An error at this element: its file, line and tag.
    pub fn err(&self, kind: &'static str, message: impl Into<String>) -> ImportError {
        ImportError::new(Some(self.line), self.describe(), kind, message).in_file(&self.file)
    }
}

pub use crate::text::{elide, short};

/// Depth (the root element 1) from which an element may not have children: MuJoCo's XML reader
/// (tinyxml2, its `TINYXML2_MAX_ELEMENT_DEPTH`) refuses a document nested so deep with
/// `XML_ELEMENT_DEPTH_EXCEEDED` (measured on MuJoCo 4.2: 496 nested bodies under `<worldbody>`
/// load, 497 do not).
pub const MAX_DEPTH: usize = 499;

/// How many files one model may include in all (MuJoCo includes each file at most once, so a
/// model of N files includes at most N − 1; the bound only stops a runaway).
const MAX_FILES: usize = 10_000;

/// Every file a model is read from, in the order read, with its bytes (they join the body's
/// fingerprint).
#[derive(Debug, Default)]
pub struct Sources {
    /// The files.
    pub files: Vec<PathBuf>,
    /// Their bytes, concatenated in that order.
    pub bytes: Vec<u8>,
}

impl Sources {
    /// The bytes of `path` (a mesh), recording the file.
    pub fn read(&mut self, path: &Path) -> std::io::Result<Vec<u8>> {
        let bytes = std::fs::read(path)?;
        self.files.push(path.to_path_buf());
        self.bytes.extend_from_slice(&bytes);
        Ok(bytes)
    }

    /// Reads `path` as UTF-8 XML into its root element, recording the file.
    pub fn parse(&mut self, path: &Path) -> Result<Element, ImportError> {
        if self.files.len() >= MAX_FILES {
            return Err(ImportError::new(
                None,
                "include",
                "too_many_files",
                format!("more than {MAX_FILES} files included"),
            )
            .in_file(path));
        }
        let bytes = std::fs::read(path).map_err(|e| {
            ImportError::new(None, "file", "unreadable", format!("cannot read it: {e}"))
                .in_file(path)
        })?;
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            let (line, column) = line_column(&bytes, e.valid_up_to());
            ImportError::new(
                Some(line),
                "file",
                "not_utf8",
                format!("not UTF-8 text: the byte at line {line}, column {column} is not UTF-8"),
            )
            .in_file(path)
        })?;
        let text = as_tinyxml_reads(text);
        let doc = roxmltree::Document::parse(&text).map_err(|e| {
            ImportError::new(
                Some(u64::from(e.pos().row)),
                "XML",
                "malformed_xml",
                format!("malformed XML: {e}"),
            )
            .in_file(path)
        })?;
        let file: Arc<Path> = Arc::from(path);
        let root = convert(&doc.root_element(), &text, &file)?;
        self.files.push(path.to_path_buf());
        self.bytes.extend_from_slice(&bytes);
        Ok(root)
    }
}

/// The text as MuJoCo's XML reader (tinyxml2) takes it where the XML rules are stricter: it
/// reads a C string, so a NUL byte ends the file; it takes an XML declaration after leading
/// white space, which is blanked (line numbers kept).
fn as_tinyxml_reads(text: &str) -> std::borrow::Cow<'_, str> {
    let text = text.split('\0').next().unwrap_or_default();
    let lead = text.len() - text.trim_start().len();
    if lead > 0 && text[lead..].starts_with("<?xml") {
        if let Some(end) = text[lead..].find("?>") {
            let mut out = String::with_capacity(text.len());
            out.push_str(&text[..lead]);
            out.push_str(&" ".repeat(end + 2));
            out.push_str(&text[lead + end + 2..]);
            return std::borrow::Cow::Owned(out);
        }
    }
    std::borrow::Cow::Borrowed(text)
}

/// The (line, column) of byte `at` of `bytes`, both 1-based.
fn line_column(bytes: &[u8], at: usize) -> (u64, u64) {
    let before = &bytes[..at.min(bytes.len())];
    let line = before.iter().filter(|b| **b == b'\n').count() as u64 + 1;
    let column = before.iter().rev().take_while(|b| **b != b'\n').count() as u64 + 1;
    (line, column)
}

/// The 1-based line of each byte offset, by a binary search in the offsets of the line starts
/// (roxmltree's `text_pos_at` scans from the start of the text each time, which made reading
/// a file of n elements take time in n²).
struct Lines(Vec<usize>);

impl Lines {
    fn of(text: &str) -> Self {
        Self(text.match_indices('\n').map(|(i, _)| i).collect())
    }

    fn at(&self, offset: usize) -> u64 {
        self.0.partition_point(|&nl| nl < offset) as u64 + 1
    }
}

/// An element and its children, depth first without recursion (a file nested deeper than
/// [`MAX_DEPTH`] is refused before anything is built from it).
fn convert<'a, 'i>(
    root: &roxmltree::Node<'a, 'i>,
    text: &str,
    file: &Arc<Path>,
) -> Result<Element, ImportError> {
    let lines = Lines::of(text);
    // A name in a namespace keeps its prefix (`drake:joint`, `xacro:name`): a reader can tell
    // a format's extensions by it.
    let qualified = |n: &roxmltree::Node, uri: Option<&str>, local: &str| match uri
        .and_then(|u| n.lookup_prefix(u))
    {
        Some(prefix) if !prefix.is_empty() => format!("{prefix}:{local}"),
        _ => local.to_owned(),
    };
    let make = |n: &roxmltree::Node| Element {
        tag: qualified(n, n.tag_name().namespace(), n.tag_name().name()),
        attrs: n
            .attributes()
            .map(|a| (qualified(n, a.namespace(), a.name()), a.value().to_owned()))
            .collect(),
        children: Vec::new(),
        line: lines.at(n.range().start),
        file: file.clone(),
    };
    // A stack of (node, its element, its element children still to visit).
    fn elements<'a, 'i>(n: &roxmltree::Node<'a, 'i>) -> Vec<roxmltree::Node<'a, 'i>> {
        n.children().filter(|c| c.is_element()).collect()
    }
    let mut stack = vec![(make(root), {
        let mut k = elements(root);
        k.reverse();
        k
    })];
    loop {
        let depth = stack.len();
        let Some((_, todo)) = stack.last_mut() else {
            unreachable!("the root stays on the stack until it is returned")
        };
        match todo.pop() {
            Some(child) => {
                let kids = elements(&child);
                if depth + 1 >= MAX_DEPTH && !kids.is_empty() {
                    return Err(ImportError::new(
                        Some(lines.at(child.range().start)),
                        format!("<{}>", child.tag_name().name()),
                        "too_deep",
                        format!(
                            "elements nested {} deep: MuJoCo's XML reader refuses more than {MAX_DEPTH} levels (XML_ELEMENT_DEPTH_EXCEEDED), and so do we",
                            depth + 2,
                        ),
                    )
                    .in_file(file));
                }
                let mut kids = kids;
                kids.reverse();
                stack.push((make(&child), kids));
            }
            None => {
                let (done, _) = stack.pop().expect("non-empty");
                match stack.last_mut() {
                    Some((parent, _)) => parent.children.push(done),
                    None => return Ok(done),
                }
            }
        }
    }
}

/// The closest of `known` to `given` (Levenshtein distance at most a third of its length,
/// rounded: none for a name of one character), for "did you mean".
pub fn closest<'k>(given: &str, known: impl IntoIterator<Item = &'k str>) -> Option<&'k str> {
    let limit = (given.chars().count() + 1) / 3;
    known
        .into_iter()
        .map(|k| (distance(given, k), k))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, k)| (*d, *k))
        .map(|(_, k)| k)
}

/// The Levenshtein distance of `a` and `b` (in characters).
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for j in 0..b.len() {
            let cur = row[j + 1];
            row[j + 1] = if ca == b[j] {
                prev
            } else {
                1 + prev.min(cur).min(row[j])
            };
            prev = cur;
        }
    }
    row[b.len()]
}

/// " (did you mean `x`?)" or nothing.
pub fn did_you_mean<'k>(given: &str, known: impl IntoIterator<Item = &'k str>) -> String {
    closest(given, known).map_or_else(String::new, |k| format!(" (did you mean `{k}`?)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_and_suggestions() {
        assert_eq!(distance("rpyy", "rpy"), 1);
        assert_eq!(distance("kitten", "sitting"), 3);
        assert_eq!(distance("", "abc"), 3);
        assert_eq!(closest("rpyy", ["xyz", "rpy"]), Some("rpy"));
        assert_eq!(closest("eulr", ["euler", "quat", "pos"]), Some("euler"));
        assert_eq!(closest("zzzzzz", ["euler", "quat", "pos"]), None);
        assert_eq!(closest("k", ["j"]), None);
    }

    #[test]
    fn deep_nesting_is_refused_without_recursion() {
        let dir = std::env::temp_dir().join(format!("overturn-xml-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("deep.xml");
        let n = 20_000;
        let text = format!("<a>{}{}</a>", "<b>".repeat(n), "</b>".repeat(n));
        std::fs::write(&path, text).unwrap();
        let e = Sources::default().parse(&path).unwrap_err();
        assert_eq!(e.kind, "too_deep");
        // 496 levels below a root and a second level, as MuJoCo's reader takes them.
        let ok = format!("<a><w>{}{}</w></a>", "<b>".repeat(496), "</b>".repeat(496));
        std::fs::write(&path, ok).unwrap();
        Sources::default().parse(&path).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}
