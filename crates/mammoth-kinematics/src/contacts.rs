//! Which legs touch the ground: the contact vector c of sec. 4.2.2 as a set.

use std::fmt;

use crate::{KinematicsError, LEG_COUNT};

/// A set of legs (0-based inside, shown 1-based), iterated in leg order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ContactSet(u8);

impl ContactSet {
    /// All four legs.
    pub const ALL: ContactSet = ContactSet(0b1111);
    /// No leg.
    pub const NONE: ContactSet = ContactSet(0);

    /// The set of the given 0-based leg indices.
    pub fn from_indices(indices: &[usize]) -> Result<Self, KinematicsError> {
        let mut bits = 0u8;
        for &i in indices {
            if i >= LEG_COUNT {
                return Err(KinematicsError::UnknownLeg { leg: i + 1 });
            }
            bits |= 1 << i;
        }
        Ok(Self(bits))
    }

    /// The set of the given leg numbers 1..=4, as people write them.
    pub fn from_leg_numbers(numbers: &[usize]) -> Result<Self, KinematicsError> {
        let mut indices = Vec::with_capacity(numbers.len());
        for &n in numbers {
            if !(1..=LEG_COUNT).contains(&n) {
                return Err(KinematicsError::UnknownLeg { leg: n });
            }
            indices.push(n - 1);
        }
        Self::from_indices(&indices)
    }

    /// Every leg except the 0-based `leg` (one leg lifted).
    pub fn all_but(leg: usize) -> Self {
        Self(Self::ALL.0 & !(1 << leg))
    }

    /// The set with the 0-based `leg` added (a leg past the fourth adds nothing).
    pub fn with(self, leg: usize) -> Self {
        if leg < LEG_COUNT {
            Self(self.0 | (1 << leg))
        } else {
            self
        }
    }

    /// Whether the 0-based `leg` is in the set.
    pub fn contains(&self, leg: usize) -> bool {
        leg < LEG_COUNT && self.0 & (1 << leg) != 0
    }

    /// Number of legs in the set.
    pub fn len(&self) -> usize {
        self.0.count_ones() as usize
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.0 == 0
    }

    /// The 0-based leg indices in the set, in leg order.
    pub fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        (0..LEG_COUNT).filter(|&i| self.contains(i))
    }
}

impl Default for ContactSet {
    fn default() -> Self {
        Self::ALL
    }
}

impl fmt::Display for ContactSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let numbers: Vec<String> = self.iter().map(|i| (i + 1).to_string()).collect();
        f.write_str(&numbers.join(","))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leg_numbers_are_one_based() {
        let c = ContactSet::from_leg_numbers(&[1, 2, 4]).unwrap();
        assert_eq!(c.iter().collect::<Vec<_>>(), vec![0, 1, 3]);
        assert_eq!(c, ContactSet::all_but(2));
        assert_eq!(c.to_string(), "1,2,4");
        assert_eq!(c.len(), 3);
        assert!(ContactSet::from_leg_numbers(&[0]).is_err());
        assert!(ContactSet::from_leg_numbers(&[5]).is_err());
    }
}
