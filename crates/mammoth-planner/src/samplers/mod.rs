//! State samplers: SampleFree with HBFMT*'s tunnel bias (Algs 7-8) and the informed sets of
//! Informed RRT* and BIT*.

pub mod informed;
pub(crate) mod sampling;
