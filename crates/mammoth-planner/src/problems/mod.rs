//! The problems: MAMMOTH's 8-DOF problem of sec. 6.4 and the abstract box problems.

pub(crate) mod boxes;
pub(crate) mod rover;
pub(crate) mod rover_body;
