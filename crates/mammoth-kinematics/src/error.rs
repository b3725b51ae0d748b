//! The crate's error type (hand-written: the crate depends on nalgebra only).

use std::fmt;

/// Why the thighs cannot put a wheel on the terrain within q_U's limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unreachable {
    /// Even with the thigh at its lowest angle (wheel highest) the wheel is below the terrain.
    TerrainTooHigh,
    /// Even with the thigh at its highest angle (wheel lowest) the wheel is above the terrain.
    TerrainTooLow,
}

/// Errors of the kinematic model.
#[derive(Clone, Debug, PartialEq)]
pub enum KinematicsError {
    /// A leg number outside 1..=4.
    UnknownLeg {
        /// The number given (1-based).
        leg: usize,
    },
    /// Too few legs in contact for the requested quantity.
    TooFewContacts {
        /// Legs in contact.
        count: usize,
        /// Legs needed.
        needed: usize,
    },
    /// A thigh actuator stroke that no upper-thigh angle produces (App. A.5).
    StrokeOutOfRange {
        /// The stroke given (m).
        stroke: f64,
    },
    /// The thigh solve found no q_U within its limits (App. A.5, eqs A.21-A.22).
    ThighUnreachable {
        /// The leg (0-based).
        leg: usize,
        /// Which way it fails.
        reason: Unreachable,
    },
    /// A numerical decomposition failed (singular configuration).
    Singular(&'static str),
}

impl fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::UnknownLeg { leg } => {
                write!(f, "there is no leg {leg}: legs are numbered 1 to 4")
            }
            Self::TooFewContacts { count, needed } => {
                write!(f, "{count} leg(s) in contact, at least {needed} needed")
            }
            Self::StrokeOutOfRange { stroke } => write!(
                f,
                "thigh stroke {:.1} mm is outside the actuator triangle's range",
                stroke * 1e3
            ),
            Self::ThighUnreachable { leg, reason } => {
                let why = match reason {
                    Unreachable::TerrainTooHigh => {
                        "the terrain is above the wheel even with the thigh at its lowest angle"
                    }
                    Unreachable::TerrainTooLow => {
                        "the terrain is below the wheel even with the thigh at its highest angle"
                    }
                };
                write!(f, "leg {} cannot reach the terrain: {why}", leg + 1)
            }
            Self::Singular(what) => write!(f, "singular configuration: {what}"),
        }
    }
}

impl std::error::Error for KinematicsError {}
