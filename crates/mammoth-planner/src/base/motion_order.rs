//! The order in which the states along a motion are checked.

/// The intermediate states `1..steps` of a motion cut into `steps` equal parts, coarse to
/// fine: the largest power of two below `steps` first, then the odd multiples of each smaller
/// power down to the odd numbers (for 8 parts: 4, 2, 6, 1, 3, 5, 7).
///
/// Whether a motion is free does not depend on the order (every state must be), but its cost
/// does. A motion that is not free usually runs through an obstacle: in Mars Lab Boxes 91 % of
/// the motions FMT* tries are not free, with 74 % of their states in collision on average, and
/// going from one end checks 5.7 states per motion where this order checks 3.0 (2.1 of them
/// free, and so the dearer kind, against 4.8). It is the order of OMPL's
/// `DiscreteMotionValidator` (midpoints first), without its queue.
pub(crate) fn coarse_to_fine(steps: usize) -> impl Iterator<Item = usize> {
    let top = match steps {
        0 | 1 => None,
        _ => Some(1usize << (usize::BITS - 1 - (steps - 1).leading_zeros())),
    };
    std::iter::successors(top, |&p| (p > 1).then_some(p / 2))
        .flat_map(move |p| (p..steps).step_by(2 * p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn eight_parts_go_midpoint_first() {
        assert_eq!(coarse_to_fine(8).collect::<Vec<_>>(), [4, 2, 6, 1, 3, 5, 7]);
        assert_eq!(coarse_to_fine(5).collect::<Vec<_>>(), [4, 2, 1, 3]);
        assert_eq!(coarse_to_fine(2).collect::<Vec<_>>(), [1]);
        assert_eq!(coarse_to_fine(1).count(), 0);
        assert_eq!(coarse_to_fine(0).count(), 0);
    }

    proptest! {
        #[test]
        fn every_intermediate_state_comes_once(steps in 0usize..5000) {
            let mut order: Vec<usize> = coarse_to_fine(steps).collect();
            order.sort_unstable();
            let expected: Vec<usize> = (1..steps).collect();
            prop_assert_eq!(order, expected);
        }

        #[test]
        fn a_state_of_each_coarser_level_comes_before_the_finer_ones(steps in 2usize..5000) {
            // The 2-adic order of the states (the power of two that divides them) never grows.
            let levels: Vec<u32> = coarse_to_fine(steps).map(usize::trailing_zeros).collect();
            prop_assert!(levels.windows(2).all(|w| w[0] >= w[1]));
        }
    }
}
