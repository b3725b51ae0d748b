//! The planners' data structures: the nearest-neighbour index and the queues' ranked keys.

pub(crate) mod nearest;
pub(crate) mod ranked;
