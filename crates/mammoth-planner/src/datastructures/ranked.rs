//! A value ranked by a cost: the entries of the planners' priority queues and the candidates of
//! nearest-neighbour search, ordered by cost (total order on f64) and then by the value, so that
//! ties break the same way on every run.

/// `value` ranked by `cost`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Ranked<T>(pub f64, pub T);

impl<T: Ord> Eq for Ranked<T> {}

impl<T: Ord> PartialOrd for Ranked<T> {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl<T: Ord> Ord for Ranked<T> {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}
