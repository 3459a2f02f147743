//! MuJoCo's MJCF schema, as MuJoCo 4.2 prints it (`mjcf_schema.txt`, from its own
//! `mj_printSchema`): which elements may hold which, how many times, and which attributes each
//! takes. MuJoCo refuses a file with an element or attribute its schema does not list, and so
//! do we: the whole document is checked before anything is read from it, the elements we
//! skip included, so that a misspelt attribute anywhere is named with its file, line and the
//! closest known name.
//!
//! Two elements MuJoCo reads outside the printed table are added here as its XML reference
//! describes them: `<frame>` (a body's children under a moved frame) and `<replicate>`.

use super::xml::{did_you_mean, Element};
use super::ImportError;
use std::collections::HashMap;
use std::sync::OnceLock;

/// How often an element may appear in its parent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Times {
    /// `!`: exactly once.
    Once,
    /// `?`: at most once.
    AtMostOnce,
    /// `*`: any number.
    Any,
    /// `R`: any number, and it may hold itself (recursive).
    Recursive,
}

/// One element of the schema.
#[derive(Debug)]
struct Node {
    name: String,
    times: Times,
    attrs: Vec<String>,
    children: Vec<usize>,
}

/// The schema's elements, the root (`mujoco`) first.
struct Schema {
    nodes: Vec<Node>,
}

/// The attributes of `<frame>` (MuJoCo's XML reference: a frame has a name, a childclass and
/// an orientation; its children are a body's).
const FRAME_ATTRS: [&str; 12] = [
    "name",
    "childclass",
    "class",
    "scale",
    "massscale",
    "scaling",
    "pos",
    "quat",
    "axisangle",
    "xyaxes",
    "zaxis",
    "euler",
];

/// The attributes of `<replicate>` (refused when read, but known).
const REPLICATE_ATTRS: [&str; 6] = ["count", "offset", "euler", "sep", "prefix", "axisangle"];

fn schema() -> &'static Schema {
    static SCHEMA: OnceLock<Schema> = OnceLock::new();
    SCHEMA.get_or_init(|| parse(include_str!("mjcf_schema.txt")))
}

/// The printed schema: an element per line (three spaces a level, its name and `(times)` in the
/// first 30 columns, attributes after), attributes continued on lines blank in those columns.
fn parse(text: &str) -> Schema {
    let mut nodes: Vec<Node> = Vec::new();
    // The open element at each depth.
    let mut open: Vec<usize> = Vec::new();
    for line in text.lines() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let head: String = line.chars().take(30).collect();
        let tail: String = line.chars().skip(30).collect();
        let attrs = tail.split_whitespace().map(str::to_owned);
        if head.trim().is_empty() {
            if let Some(last) = nodes.last_mut() {
                last.attrs.extend(attrs);
            }
            continue;
        }
        let depth = (head.len() - head.trim_start().len()) / 3;
        let mut words = head.split_whitespace();
        let name = words.next().unwrap_or_default().to_owned();
        let times = match words.next() {
            Some("(!)") => Times::Once,
            Some("(?)") => Times::AtMostOnce,
            Some("(R)") => Times::Recursive,
            _ => Times::Any,
        };
        open.truncate(depth);
        let index = nodes.len();
        nodes.push(Node {
            name,
            times,
            attrs: attrs.collect(),
            children: Vec::new(),
        });
        if let Some(&parent) = open.last() {
            nodes[parent].children.push(index);
        }
        open.push(index);
    }
    // <frame> and <replicate> hold what a body holds.
    if let Some(body) = nodes.iter().position(|n| n.name == "(world)body") {
        for (name, attrs) in [
            ("frame", &FRAME_ATTRS[..]),
            ("replicate", &REPLICATE_ATTRS[..]),
        ] {
            let index = nodes.len();
            let children = nodes[body].children.clone();
            nodes.push(Node {
                name: name.to_owned(),
                times: Times::Recursive,
                attrs: attrs.iter().map(|a| (*a).to_owned()).collect(),
                children,
            });
            nodes[body].children.push(index);
        }
    }
    Schema { nodes }
}

impl Schema {
    /// The schema node of a child `tag` of the element of node `parent`.
    fn child(&self, parent: usize, tag: &str) -> Option<usize> {
        let p = &self.nodes[parent];
        // The printed `(world)body` is `<worldbody>` in `<mujoco>` and `<body>` below it.
        let body_tag = if parent == 0 { "worldbody" } else { "body" };
        let matches = |n: &Node| n.name == tag || (n.name == "(world)body" && tag == body_tag);
        if p.times == Times::Recursive && matches(p) {
            return Some(parent);
        }
        // A frame or replicate holds bodies: the body's node, as its own children say.
        p.children
            .iter()
            .copied()
            .find(|&c| matches(&self.nodes[c]))
            .or_else(|| {
                (matches!(p.name.as_str(), "frame" | "replicate") && tag == "body")
                    .then(|| self.nodes.iter().position(|n| n.name == "(world)body"))
                    .flatten()
            })
    }
}

/// Checks `root` (a `<mujoco>` element, its includes expanded) against the schema: every child
/// element known to its parent and within its count, every attribute known to its element.
pub fn check(root: &Element) -> Result<(), ImportError> {
    let s = schema();
    if !root.is("mujoco") {
        return Err(root.err("not_mjcf", "an MJCF file's root element is <mujoco>"));
    }
    // Depth first without recursion: (element, its schema node).
    let mut stack: Vec<(&Element, usize)> = vec![(root, 0)];
    while let Some((e, node)) = stack.pop() {
        let n = &s.nodes[node];
        for (name, _) in &e.attrs {
            if !n.attrs.iter().any(|a| a == name) {
                return Err(e.err(
                    "unknown_attribute",
                    format!(
                        "`{}` is not an attribute of <{}> in MuJoCo's schema, which refuses it{}",
                        super::xml::elide(name),
                        e.tag,
                        did_you_mean(name, n.attrs.iter().map(String::as_str))
                    ),
                ));
            }
        }
        let mut counts: HashMap<usize, usize> = HashMap::new();
        for c in &e.children {
            let Some(k) = s.child(node, &c.tag) else {
                let known: Vec<&str> = n
                    .children
                    .iter()
                    .map(|&k| match s.nodes[k].name.as_str() {
                        "(world)body" => "body",
                        other => other,
                    })
                    .collect();
                return Err(c.err(
                    "unknown_element",
                    format!(
                        "<{}> is not an element of <{}> in MuJoCo's schema, which refuses it{}",
                        super::xml::elide(&c.tag),
                        e.tag,
                        did_you_mean(&c.tag, known.iter().copied())
                    ),
                ));
            };
            let count = counts.entry(k).or_default();
            *count += 1;
            if *count > 1 && matches!(s.nodes[k].times, Times::Once | Times::AtMostOnce) {
                return Err(c.err(
                    "duplicate_element",
                    format!(
                        "a second <{}> in <{}>: MuJoCo's schema allows one",
                        c.tag, e.tag
                    ),
                ));
            }
            stack.push((c, k));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_printed_schema_is_read_whole() {
        let s = schema();
        assert_eq!(s.nodes[0].name, "mujoco");
        let body = s.nodes.iter().find(|n| n.name == "(world)body").unwrap();
        for a in ["pos", "quat", "childclass", "mocap", "euler"] {
            assert!(body.attrs.iter().any(|x| x == a), "body lacks {a}");
        }
        let names: Vec<&str> = body
            .children
            .iter()
            .map(|&k| s.nodes[k].name.as_str())
            .collect();
        for c in ["inertial", "joint", "geom", "site", "frame"] {
            assert!(names.contains(&c), "body lacks <{c}>: {names:?}");
        }
        let inertial = s.nodes.iter().find(|n| n.name == "inertial").unwrap();
        assert_eq!(inertial.times, Times::AtMostOnce);
        assert!(inertial.attrs.iter().any(|a| a == "fullinertia"));
        // An element's attributes continue over several lines.
        let joint = &s.nodes[body.children[1]];
        assert_eq!(joint.name, "joint");
        assert!(joint.attrs.iter().any(|a| a == "type") && joint.attrs.iter().any(|a| a == "user"));
    }
}
