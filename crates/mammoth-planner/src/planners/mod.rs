//! The planners (Table 6.1) and what they share: the roadmap of the FMT* family, its trees,
//! the growing tree of the anytime planners, and one entry point ([`crate::plan`]).

pub(crate) mod bfmt;
pub(crate) mod bitstar;
pub(crate) mod dispatch;
pub(crate) mod fmt;
pub(crate) mod fmt_tree;
pub(crate) mod hbfmt;
pub(crate) mod incremental;
pub(crate) mod outcome;
pub(crate) mod roadmap;
pub(crate) mod rrtstar;
