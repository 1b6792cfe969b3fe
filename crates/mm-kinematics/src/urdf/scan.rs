//! The raw scan: one quick-xml pass over the document that keeps the line and the attribute
//! text of every top-level `<link>` and `<joint>` and of the joint children kinematics needs.

use std::collections::HashMap;
use std::fmt;

use quick_xml::encoding::Decoder;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use super::error::{KindResult, UrdfErrorKind};

/// One element's start tag: its line and attributes as written (entities resolved).
#[derive(Debug, Default)]
pub(super) struct Element {
    pub(super) line: usize,
    pub(super) attrs: Vec<(String, String)>,
}

impl Element {
    pub(super) fn get(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// A top-level `<joint>` and the children that matter for kinematics.
#[derive(Debug, Default)]
pub(super) struct RawJoint {
    pub(super) line: usize,
    pub(super) name: String,
    pub(super) joint_type: String,
    pub(super) parent: Option<Element>,
    pub(super) child: Option<Element>,
    pub(super) origin: Option<Element>,
    pub(super) axis: Option<Element>,
    pub(super) limit: Option<Element>,
    pub(super) mimic: Option<Element>,
}

/// A `<collision>` or `<visual>` of a top-level `<link>`: where it is and what it is, as
/// written (read into numbers only when a robot description asks for them).
#[derive(Debug, Default)]
pub(super) struct RawShape {
    /// The owning link.
    pub(super) link: String,
    pub(super) line: usize,
    /// `<collision>` (true) or `<visual>`.
    pub(super) collision: bool,
    pub(super) origin: Option<Element>,
    /// The element inside `<geometry>` (`cylinder`, `sphere`, `box`, `mesh`, ...) and its tag.
    pub(super) geometry: Option<(String, Element)>,
    /// Line of a second `<origin>`, `<geometry>` or shape element, which makes it ambiguous.
    pub(super) second: Option<usize>,
}

/// What the scan keeps of a document.
#[derive(Debug, Default)]
pub(super) struct Document {
    pub(super) robot_name: String,
    /// (major, minor) of `<robot version>`; 1.0 when absent or malformed, as urdf-rs does.
    pub(super) version: (u32, u32),
    /// Link name → line.
    pub(super) links: HashMap<String, usize>,
    pub(super) joints: Vec<RawJoint>,
    /// Every `<collision>` and `<visual>` of every top-level link, in document order.
    pub(super) shapes: Vec<RawShape>,
}

/// Byte offset → line, for offsets that mostly grow.
struct LineCounter<'a> {
    text: &'a [u8],
    offset: usize,
    line: usize,
}

impl<'a> LineCounter<'a> {
    fn new(text: &'a str) -> Self {
        Self {
            text: text.as_bytes(),
            offset: 0,
            line: 1,
        }
    }

    fn line_at(&mut self, offset: usize) -> usize {
        let offset = offset.min(self.text.len());
        if offset < self.offset {
            self.offset = 0;
            self.line = 1;
        }
        self.line += self.text[self.offset..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.offset = offset;
        self.line
    }
}

/// Deepest element nesting accepted. Real URDF files nest 5 to 7 levels (robot, link,
/// collision, geometry, shape; gazebo blocks a little deeper); urdf-rs's recursive reader
/// overflows a 2 MiB thread stack by 1,000 levels (debug build; found with the regression
/// input `tests/data/fuzz_regressions/deep_nesting.urdf`), so the
/// scan refuses such documents before urdf-rs sees them.
const MAX_DEPTH: usize = 64;

const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

fn malformed(line: usize, message: impl fmt::Display) -> UrdfErrorKind {
    UrdfErrorKind::MalformedXml {
        line,
        message: message.to_string(),
    }
}

/// Name and attributes of a start tag; rejects xacro leftovers anywhere in the document.
fn read_element(
    start: &BytesStart<'_>,
    line: usize,
    decoder: Decoder,
) -> KindResult<(String, Element)> {
    let name = String::from_utf8_lossy(start.name().as_ref()).into_owned();
    if name.starts_with("xacro:") {
        return Err(UrdfErrorKind::UnexpandedXacro {
            line,
            element: name,
            attribute: String::new(),
            value: String::new(),
        });
    }
    let mut attrs = Vec::new();
    for attr in start.attributes() {
        let attr = attr.map_err(|e| malformed(line, format!("<{name}>: {e}")))?;
        let key = String::from_utf8_lossy(attr.key.as_ref()).into_owned();
        let value = attr
            .decode_and_unescape_value(decoder)
            .map_err(|e| malformed(line, format!("<{name} {key}>: {e}")))?
            .into_owned();
        if value.contains("$(") || value.contains("${") {
            return Err(UrdfErrorKind::UnexpandedXacro {
                line,
                element: name,
                attribute: key,
                value,
            });
        }
        attrs.push((key, value));
    }
    Ok((name, Element { line, attrs }))
}

fn parse_version(value: Option<&str>) -> (u32, u32) {
    value
        .and_then(|v| {
            let (major, minor) = v.trim().split_once('.')?;
            Some((major.parse().ok()?, minor.parse().ok()?))
        })
        .unwrap_or((1, 0))
}

/// Reads the document once with quick-xml, keeping what the chain needs.
pub(super) fn scan(xml: &str) -> KindResult<Document> {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().enable_all_checks(true);
    let decoder = reader.decoder();
    let mut lines = LineCounter::new(xml);
    let mut doc = Document {
        version: (1, 0),
        ..Document::default()
    };
    let mut joint_lines: HashMap<String, usize> = HashMap::new();
    // Open elements (name, line); the top-level joint being read, if any.
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut joint: Option<RawJoint> = None;
    // The top-level link being read, and whether a <collision>/<visual> and its <geometry>
    // are open in it (with what of them has been seen, to flag a second one).
    let mut link_open: Option<String> = None;
    let (mut shape_open, mut geometry_open) = (false, false);
    let (mut shape_origin_seen, mut geometry_seen) = (false, false);
    let mut seen_root = false;

    loop {
        let before = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(e) => {
                let at = usize::try_from(reader.error_position()).unwrap_or(usize::MAX);
                return Err(malformed(lines.line_at(at), e));
            }
        };
        let (start, is_empty) = match &event {
            Event::Start(s) => (s, false),
            Event::Empty(s) => (s, true),
            Event::End(_) => {
                let closed = stack.pop();
                // Closing a child of <robot>: if a joint was open, it is this one.
                if closed.is_some() && stack.len() == 1 {
                    if let Some(j) = joint.take() {
                        finish_joint(j, &mut doc, &mut joint_lines)?;
                    }
                    link_open = None;
                }
                if closed.is_some() && stack.len() == 2 {
                    (shape_open, shape_origin_seen, geometry_seen) = (false, false, false);
                }
                if closed.is_some() && stack.len() == 3 {
                    geometry_open = false;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        // Whitespace before a tag is its own text event, so the tag starts at `before`;
        // searching for '<' keeps the line right even if that changes.
        let at = xml
            .get(before..)
            .and_then(|rest| rest.find('<'))
            .map_or(before, |i| before + i);
        let line = lines.line_at(at);
        if stack.len() == MAX_DEPTH {
            return Err(UrdfErrorKind::NestedTooDeep {
                line,
                limit: MAX_DEPTH,
            });
        }
        let (name, element) = read_element(start, line, decoder)?;
        match stack.len() {
            0 => {
                if seen_root {
                    return Err(malformed(
                        line,
                        format!("a second root element <{name}> after </robot>"),
                    ));
                }
                seen_root = true;
                if name != "robot" {
                    return Err(UrdfErrorKind::NotARobot { line, root: name });
                }
                doc.robot_name = element.get("name").unwrap_or_default().to_owned();
                doc.version = parse_version(element.get("version"));
            }
            1 if name == "link" => {
                let link = element
                    .get("name")
                    .ok_or_else(|| missing_attr(line, "<link>", "name"))?;
                if let Some(&first_line) = doc.links.get(link) {
                    return Err(UrdfErrorKind::DuplicateName {
                        line,
                        first_line,
                        element: "link".into(),
                        name: link.to_owned(),
                    });
                }
                doc.links.insert(link.to_owned(), line);
                if !is_empty {
                    link_open = Some(link.to_owned());
                }
            }
            1 if name == "joint" => {
                let j = start_joint(&element)?;
                if is_empty {
                    finish_joint(j, &mut doc, &mut joint_lines)?;
                } else {
                    joint = Some(j);
                }
            }
            2 => {
                if let Some(j) = joint.as_mut() {
                    add_joint_child(j, &name, element)?;
                } else if let Some(link) = &link_open {
                    if name == "collision" || name == "visual" {
                        doc.shapes.push(RawShape {
                            link: link.clone(),
                            line,
                            collision: name == "collision",
                            ..RawShape::default()
                        });
                        shape_open = !is_empty;
                    }
                }
            }
            3 if shape_open => {
                if let Some(shape) = doc.shapes.last_mut() {
                    match name.as_str() {
                        "origin" => set_shape_part(shape, &mut shape_origin_seen, line, |s| {
                            s.origin = Some(element)
                        }),
                        "geometry" => {
                            if geometry_seen {
                                shape.second.get_or_insert(line);
                            }
                            geometry_seen = true;
                            geometry_open = !is_empty;
                        }
                        _ => {}
                    }
                }
            }
            4 if geometry_open => {
                if let Some(shape) = doc.shapes.last_mut() {
                    if shape.geometry.is_some() {
                        shape.second.get_or_insert(line);
                    } else {
                        shape.geometry = Some((name.clone(), element));
                    }
                }
            }
            _ => {}
        }
        if !is_empty {
            stack.push((name, line));
        }
    }
    if let Some((name, line)) = stack.last() {
        return Err(malformed(*line, format!("<{name}> is never closed")));
    }
    if !seen_root {
        return Err(malformed(lines.line_at(xml.len()), "no root element"));
    }
    Ok(doc)
}

/// Fills one part of a shape, noting the line of a second one.
fn set_shape_part(
    shape: &mut RawShape,
    seen: &mut bool,
    line: usize,
    set: impl FnOnce(&mut RawShape),
) {
    if *seen {
        shape.second.get_or_insert(line);
    } else {
        set(shape);
    }
    *seen = true;
}

pub(super) fn missing_attr(
    line: usize,
    element: impl Into<String>,
    attribute: &str,
) -> UrdfErrorKind {
    UrdfErrorKind::MissingAttribute {
        line,
        element: element.into(),
        attribute: attribute.into(),
    }
}

fn start_joint(element: &Element) -> KindResult<RawJoint> {
    let line = element.line;
    let name = element
        .get("name")
        .ok_or_else(|| missing_attr(line, "<joint>", "name"))?
        .to_owned();
    let joint_type = element
        .get("type")
        .ok_or_else(|| missing_attr(line, format!("joint \"{name}\""), "type"))?
        .to_owned();
    if !JOINT_TYPES.contains(&joint_type.as_str()) {
        return Err(UrdfErrorKind::InvalidJoint {
            line,
            reason: format!(
                "unknown joint type \"{joint_type}\" (expected one of {})",
                JOINT_TYPES.join(", ")
            ),
            joint: name,
        });
    }
    Ok(RawJoint {
        line,
        name,
        joint_type,
        ..RawJoint::default()
    })
}

fn add_joint_child(joint: &mut RawJoint, name: &str, element: Element) -> KindResult<()> {
    let slot = match name {
        "parent" => &mut joint.parent,
        "child" => &mut joint.child,
        "origin" => &mut joint.origin,
        "axis" => &mut joint.axis,
        "limit" => &mut joint.limit,
        "mimic" => &mut joint.mimic,
        _ => return Ok(()),
    };
    if let Some(first) = slot {
        // urdfdom would silently take the first; which one the author meant is unknown.
        return Err(UrdfErrorKind::InvalidJoint {
            line: element.line,
            joint: joint.name.clone(),
            reason: format!(
                "a second <{name}> element (the first is at line {})",
                first.line
            ),
        });
    }
    *slot = Some(element);
    Ok(())
}

fn finish_joint(
    joint: RawJoint,
    doc: &mut Document,
    joint_lines: &mut HashMap<String, usize>,
) -> KindResult<()> {
    for (role, element) in [("parent", &joint.parent), ("child", &joint.child)] {
        match element {
            None => {
                return Err(UrdfErrorKind::MissingElement {
                    line: joint.line,
                    joint: joint.name.clone(),
                    element: role.into(),
                })
            }
            Some(e) if e.get("link").is_none() => {
                return Err(missing_attr(
                    e.line,
                    format!("<{role}> of joint \"{}\"", joint.name),
                    "link",
                ))
            }
            Some(_) => {}
        }
    }
    // Required before URDF 1.2 on every joint; urdf-rs would reject the file without naming
    // the joint, so say which one here.
    if let Some(limit) = &joint.limit {
        if doc.version < (1, 2) && limit.get("velocity").is_none() {
            return Err(missing_velocity(&joint.name, limit.line));
        }
    }
    if let Some(&first_line) = joint_lines.get(&joint.name) {
        return Err(UrdfErrorKind::DuplicateName {
            line: joint.line,
            first_line,
            element: "joint".into(),
            name: joint.name,
        });
    }
    joint_lines.insert(joint.name.clone(), joint.line);
    doc.joints.push(joint);
    Ok(())
}

pub(super) fn missing_velocity(joint: &str, line: usize) -> UrdfErrorKind {
    missing_attr(line, format!("<limit> of joint \"{joint}\""), "velocity")
}
