//! The error of the URDF reader: the file, and what is wrong with it, naming the element.

use std::fmt;
use std::path::{Path, PathBuf};

/// Which end of the requested chain an [`UrdfErrorKind::UnknownLink`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LinkRole {
    /// The base link.
    Base,
    /// The tip link.
    Tip,
}

impl fmt::Display for LinkRole {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LinkRole::Base => "base",
            LinkRole::Tip => "tip",
        })
    }
}

/// Why a URDF could not be turned into a chain, with the file it came from (if any).
///
/// Displays as `<file>: <kind>`, or as `<kind>` for strings.
#[derive(Debug, thiserror::Error)]
#[error("{}{}", FilePrefix(.file.as_deref()), .kind)]
pub struct UrdfError {
    file: Option<PathBuf>,
    // Boxed so that `Result<_, UrdfError>` stays small on the happy path.
    kind: Box<UrdfErrorKind>,
}

struct FilePrefix<'a>(Option<&'a Path>);

impl fmt::Display for FilePrefix<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(path) => write!(f, "{}: ", path.display()),
            None => Ok(()),
        }
    }
}

impl UrdfError {
    /// The error `kind`, read from `file`.
    pub(super) fn in_file(file: &Path, kind: UrdfErrorKind) -> Self {
        Self {
            file: Some(file.to_path_buf()),
            kind: Box::new(kind),
        }
    }

    /// What is wrong.
    pub fn kind(&self) -> &UrdfErrorKind {
        &self.kind
    }

    /// The file read, or `None` when parsing a string.
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }
}

impl From<UrdfErrorKind> for UrdfError {
    fn from(kind: UrdfErrorKind) -> Self {
        Self {
            file: None,
            kind: Box::new(kind),
        }
    }
}

/// What is wrong with a URDF, naming the element at fault. Lines are 1-based and point at
/// the start tag of the element named.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfErrorKind {
    /// The file could not be read.
    #[error("cannot read the file: {message}")]
    Io {
        /// The operating system's message.
        message: String,
    },
    /// The text is not well-formed XML.
    #[error("line {line}: malformed XML: {message}")]
    MalformedXml {
        /// Line of the fault.
        line: usize,
        /// The XML parser's message.
        message: String,
    },
    /// Elements are nested deeper than any URDF needs (the reader's limit).
    #[error("line {line}: elements nested more than {limit} deep")]
    NestedTooDeep {
        /// Line of the first element past the limit.
        line: usize,
        /// The nesting limit.
        limit: usize,
    },
    /// The root element is not `<robot>`.
    #[error("line {line}: the root element is <{root}>, but a URDF has a <robot> root")]
    NotARobot {
        /// Line of the root element.
        line: usize,
        /// The root element's name.
        root: String,
    },
    /// A xacro expression (`$(...)`, `${...}`) or element (`<xacro:...>`) is left in the
    /// file: it is a xacro source, not a URDF.
    #[error(
        "line {line}: {}: unexpanded xacro; run xacro on the file and load its output",
        XacroSite(.element, .attribute, .value)
    )]
    UnexpandedXacro {
        /// Line of the element.
        line: usize,
        /// The element's name.
        element: String,
        /// The attribute holding the expression (empty for a `<xacro:...>` element).
        attribute: String,
        /// The attribute's value (empty for a `<xacro:...>` element).
        value: String,
    },
    /// A required attribute is absent.
    #[error("line {line}: {element} has no `{attribute}` attribute")]
    MissingAttribute {
        /// Line of the element.
        line: usize,
        /// The element, for example `<limit> of joint "j1"`.
        element: String,
        /// The missing attribute.
        attribute: String,
    },
    /// A joint lacks a required child element.
    #[error("line {line}: joint \"{joint}\" has no <{element}> element")]
    MissingElement {
        /// Line of the joint.
        line: usize,
        /// The joint's name.
        joint: String,
        /// The missing element (`parent` or `child`).
        element: String,
    },
    /// Two top-level `<link>` or `<joint>` elements share a name.
    #[error(
        "line {line}: a second <{element}> named \"{name}\" (the first is at line {first_line})"
    )]
    DuplicateName {
        /// Line of the second element.
        line: usize,
        /// Line of the first element.
        first_line: usize,
        /// `link` or `joint`.
        element: String,
        /// The shared name.
        name: String,
    },
    /// A joint refers to a link that no `<link>` element declares.
    #[error(
        "line {line}: joint \"{joint}\" names {role} link \"{link}\", which no <link> declares"
    )]
    UndeclaredLink {
        /// Line of the joint.
        line: usize,
        /// The joint's name.
        joint: String,
        /// `parent` or `child`.
        role: String,
        /// The undeclared link.
        link: String,
    },
    /// A link is the child of two joints, so the links do not form a tree.
    #[error("link \"{link}\" is the child of both joint \"{first}\" and joint \"{second}\"")]
    MultipleParents {
        /// The link.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second joint naming it as child.
        second: String,
    },
    /// Walking from the tip towards the base came back to a link already passed.
    #[error("the joints above link \"{link}\" form a loop")]
    KinematicLoop {
        /// A link on the loop.
        link: String,
    },
    /// The requested base or tip link is not in the file.
    #[error("{role} link \"{link}\" is not in the model")]
    UnknownLink {
        /// Base or tip.
        role: LinkRole,
        /// The requested name.
        link: String,
    },
    /// The tip link is not below the base link.
    #[error(
        "no chain from base link \"{base}\" to tip link \"{tip}\": the tip is not below the base"
    )]
    NoPath {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// The chain from base to tip has no movable joint.
    #[error("the chain from \"{base}\" to \"{tip}\" has no movable joint")]
    NoMovableJoints {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// A joint on the chain is of a type a serial chain cannot hold.
    #[error(
        "line {line}: joint \"{joint}\" on the chain is {joint_type}; only revolute, \
         continuous, prismatic and fixed joints are supported"
    )]
    UnsupportedJoint {
        /// Line of the joint.
        line: usize,
        /// The joint's name.
        joint: String,
        /// Its type (`floating`, `planar` or `spherical`).
        joint_type: String,
    },
    /// A movable joint on the chain mimics another joint, which a chain of independent
    /// joints cannot represent.
    #[error("line {line}: joint \"{joint}\" on the chain mimics joint \"{mimics}\"; mimic joints are not supported")]
    MimicJoint {
        /// Line of the `<mimic>` element.
        line: usize,
        /// The mimicking joint.
        joint: String,
        /// The joint it follows.
        mimics: String,
    },
    /// A revolute or prismatic joint on the chain lacks finite position limits.
    #[error(
        "line {line}: {joint_type} joint \"{joint}\" has no {missing}; revolute and prismatic \
         joints need finite lower and upper limits (use continuous for unlimited rotation)"
    )]
    MissingLimits {
        /// Line of the joint (or of its `<limit>`).
        line: usize,
        /// The joint's name.
        joint: String,
        /// Its type.
        joint_type: String,
        /// What is missing: `<limit> element`, `lower attribute` or `upper attribute`.
        missing: String,
    },
    /// A number of a joint on the chain is unparsable, of the wrong count, NaN or infinite.
    #[error("line {line}: joint \"{joint}\" <{element} {attribute}=\"{value}\">: {problem}")]
    BadNumber {
        /// Line of the element.
        line: usize,
        /// The joint the element belongs to.
        joint: String,
        /// The element: `origin`, `axis` or `limit`.
        element: &'static str,
        /// The attribute: `xyz`, `rpy`, `quat_xyzw`, `lower`, `upper` or `velocity`.
        attribute: &'static str,
        /// The attribute's text.
        value: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A movable joint on the chain has an axis of zero length.
    #[error("line {line}: joint \"{joint}\" <axis xyz=\"{value}\">: the axis has zero length")]
    ZeroAxis {
        /// Line of the `<axis>` element.
        line: usize,
        /// The joint's name.
        joint: String,
        /// The axis text.
        value: String,
    },
    /// The chain has more movable joints than the model's capacity `N`.
    #[error(
        "the chain has {found} movable joints, more than the model's capacity of {capacity}; \
         use a larger N"
    )]
    TooManyJoints {
        /// The capacity `N`.
        capacity: usize,
        /// Movable joints on the chain.
        found: usize,
    },
    /// A joint is inconsistent (for example lower limit above upper), or of an unknown type.
    #[error("line {line}: joint \"{joint}\": {reason}")]
    InvalidJoint {
        /// Line of the joint.
        line: usize,
        /// The joint's name.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// The file is well-formed and its chain is valid, but urdf-rs rejects the document
    /// (for example a malformed `<box size>` in some link).
    #[error("not a valid URDF document: {message}")]
    InvalidUrdf {
        /// urdf-rs's message.
        message: String,
    },
    /// A number of a link's `<collision>` or `<visual>` is unparsable, of the wrong count,
    /// NaN or infinite.
    #[error("line {line}: link \"{link}\" <{element} {attribute}=\"{value}\">: {problem}")]
    BadGeometry {
        /// Line of the element.
        line: usize,
        /// The link the shape belongs to.
        link: String,
        /// The element: `origin`, `cylinder`, `sphere` or `box`.
        element: String,
        /// The attribute: `xyz`, `rpy`, `radius`, `length` or `size`.
        attribute: &'static str,
        /// The attribute's text.
        value: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A link's `<collision>` or `<visual>` is incomplete or ambiguous (no `<geometry>`, two
    /// of them, a size that is not positive).
    #[error("line {line}: link \"{link}\": {reason}")]
    InvalidGeometry {
        /// Line of the `<collision>` or `<visual>` element.
        line: usize,
        /// The link.
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// The base kind asked for (differential drive or omnidirectional) needs a parameter the
    /// file cannot supply: pass it as an option.
    #[error("{base} base: cannot derive the {what} from the file: {hint}")]
    BaseNotDerivable {
        /// The base kind: `differential-drive` or `omnidirectional`.
        base: &'static str,
        /// The missing item, for example `wheel radius`.
        what: &'static str,
        /// Why, and the option to pass (for example `... ; pass wheel_radius=`).
        hint: String,
    },
    /// A base option given by the caller is out of range.
    #[error("base option {option} = {value}: {reason}")]
    InvalidBaseOption {
        /// The option, as named in [`BaseOptions`](super::BaseOptions).
        option: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// A base kind name that is none of `auto`, `fixed`, `diff_drive`, `omni`.
    #[error("unknown base kind \"{kind}\" (expected auto, fixed, diff_drive or omni)")]
    UnknownBaseKind {
        /// The name given.
        kind: String,
    },
}

struct XacroSite<'a>(&'a String, &'a String, &'a String);

impl fmt::Display for XacroSite<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let XacroSite(element, attribute, value) = *self;
        if attribute.is_empty() {
            write!(f, "<{element}> element")
        } else {
            write!(f, "<{element} {attribute}=\"{value}\">")
        }
    }
}

pub(super) type KindResult<T> = Result<T, UrdfErrorKind>;
