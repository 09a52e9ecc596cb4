//! The crate's error type. Every variant names what was wrong.

use std::path::PathBuf;

/// Result with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in the library, each variant carrying the
/// offending name or value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF text could not be parsed.
    #[error("URDF could not be parsed: {0}")]
    UrdfParse(String),
    /// A joint type this library does not model (floating, planar, spherical).
    #[error("joint `{joint}` has unsupported type `{kind}` (supported: revolute, continuous, prismatic, fixed)")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint names a parent link that the URDF does not define.
    #[error("joint `{joint}` names parent link `{link}`, which does not exist")]
    MissingParent {
        /// The joint.
        joint: String,
        /// The parent link it names.
        link: String,
    },
    /// A joint names a child link that the URDF does not define.
    #[error("joint `{joint}` names child link `{link}`, which does not exist")]
    MissingChild {
        /// The joint.
        joint: String,
        /// The child link it names.
        link: String,
    },
    /// A link is the child of two joints, or the joints form a cycle.
    #[error("kinematic loop: link `{link}` is reached through joint `{joint}` but already has parent joint `{other}`")]
    KinematicLoop {
        /// The link reached twice.
        link: String,
        /// The joint that reaches it again.
        joint: String,
        /// The joint that reached it first.
        other: String,
    },
    /// The URDF has no root link (every link has a parent) or more than one.
    #[error("URDF must have exactly one root link, found {found:?}")]
    Root {
        /// The root links found (none, or several).
        found: Vec<String>,
    },
    /// Two links or joints share a name.
    #[error("name `{name}` is used by more than one link or joint")]
    DuplicateName {
        /// The name.
        name: String,
    },
    /// A link with a negative mass.
    #[error("link `{link}` has negative mass {mass}")]
    NegativeMass {
        /// The link.
        link: String,
        /// Its mass (kg).
        mass: f64,
    },
    /// A link whose rotational inertia is not symmetric positive definite.
    #[error(
        "link `{link}` has an inertia that is not positive definite (ixx={ixx}, iyy={iyy}, izz={izz}, ixy={ixy}, ixz={ixz}, iyz={iyz})"
    )]
    InertiaNotPositiveDefinite {
        /// The link.
        link: String,
        /// I_xx (kg·m²), as in the URDF.
        ixx: f64,
        /// I_yy.
        iyy: f64,
        /// I_zz.
        izz: f64,
        /// I_xy.
        ixy: f64,
        /// I_xz.
        ixz: f64,
        /// I_yz.
        iyz: f64,
    },
    /// A joint axis of zero length, or a non-finite number in the URDF.
    #[error("joint `{joint}`: {reason}")]
    BadJoint {
        /// The joint.
        joint: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A frame (link or joint) name the model does not have.
    #[error("unknown frame `{name}`")]
    UnknownFrame {
        /// The name asked for.
        name: String,
    },
    /// An input vector or matrix of the wrong size.
    #[error("{what} has length {got}, expected {expected}")]
    SizeMismatch {
        /// The input.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length expected.
        expected: usize,
    },
    /// A NaN or infinite value where a finite one is required.
    #[error("{what} is not finite")]
    NonFinite {
        /// The value.
        what: String,
    },
    /// A matrix that had to be inverted is singular.
    #[error("{what} is singular")]
    Singular {
        /// The matrix.
        what: String,
    },
    /// A configuration (YAML, parameter, command-line value) that is invalid.
    #[error("invalid configuration: {0}")]
    Config(String),
    /// Any other invalid input, with what was wrong.
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
}
