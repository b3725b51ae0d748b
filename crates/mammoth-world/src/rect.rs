//! Axis-aligned rectangles in the ground plane.

/// An axis-aligned rectangle [min, max] in x, y (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Lower corner [x, y].
    pub min: [f64; 2],
    /// Upper corner [x, y].
    pub max: [f64; 2],
}

impl Rect {
    /// Whether (x, y) lies inside or on the border.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (self.min[0]..=self.max[0]).contains(&x) && (self.min[1]..=self.max[1]).contains(&y)
    }

    /// Area (m^2).
    pub fn area(&self) -> f64 {
        (self.max[0] - self.min[0]) * (self.max[1] - self.min[1])
    }

    /// Centre [x, y].
    pub fn center(&self) -> [f64; 2] {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
        ]
    }

    /// The overlap of two rectangles with a positive area, if any.
    pub fn intersection(&self, other: &Rect) -> Option<Rect> {
        let min = [self.min[0].max(other.min[0]), self.min[1].max(other.min[1])];
        let max = [self.max[0].min(other.max[0]), self.max[1].min(other.max[1])];
        (max[0] > min[0] && max[1] > min[1]).then_some(Rect { min, max })
    }

    /// This rectangle minus `hole`, as up to four disjoint rectangles.
    pub fn subtract(&self, hole: &Rect) -> Vec<Rect> {
        let Some(cut) = self.intersection(hole) else {
            return vec![*self];
        };
        let mut out = Vec::with_capacity(4);
        let mut push = |min: [f64; 2], max: [f64; 2]| {
            if max[0] > min[0] && max[1] > min[1] {
                out.push(Rect { min, max });
            }
        };
        // Full-width bands below and above the cut, then the pieces left and right of it.
        push(self.min, [self.max[0], cut.min[1]]);
        push([self.min[0], cut.max[1]], self.max);
        push([self.min[0], cut.min[1]], [cut.min[0], cut.max[1]]);
        push([cut.max[0], cut.min[1]], [self.max[0], cut.max[1]]);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subtracting_a_hole_keeps_the_rest_of_the_area() {
        let r = Rect {
            min: [0.0, 0.0],
            max: [10.0, 5.0],
        };
        let hole = Rect {
            min: [2.0, 1.0],
            max: [4.0, 6.0],
        };
        let pieces = r.subtract(&hole);
        let area: f64 = pieces.iter().map(Rect::area).sum();
        assert!((area - (50.0 - 8.0)).abs() < 1e-12);
        assert_eq!(
            r.subtract(&Rect {
                min: [20.0, 0.0],
                max: [21.0, 1.0]
            }),
            vec![r]
        );
    }
}
