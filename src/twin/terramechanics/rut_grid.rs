//! The ground's memory: the plastic sinkage the wheels have left, on a sparse grid.
//!
//! Each cell holds the deepest sinkage below the original surface that a wheel has pressed the
//! soil to (m). A wheel that comes back meets that compacted soil: it reloads elastically up to
//! the pressure that made the rut, and only then sinks further along the virgin
//! pressure-sinkage curve (Wong 2008, sec. 2.4.3, repetitive loading). The ruts are part of the
//! world's state: the same run gives the same cells, bit for bit.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// The grid's cell size (m): a quarter of the tyre's width, so that a wheel's track is four
/// cells wide.
pub const RUT_CELL: f64 = 0.02;

/// The cells' hasher: a multiply-rotate of the two indices (FxHash's step), fixed so that the
/// grid never depends on the process, and a fifth of SipHash's cost on these 8-byte keys (the
/// wheels look up and press some 200 cells a step).
#[derive(Clone, Copy, Debug, Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_i32(&mut self, i: i32) {
        self.write_u64(u64::from(i as u32));
    }

    fn write_u64(&mut self, i: u64) {
        const K: u64 = 0x51_7c_c1_b7_27_22_0a_95;
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(K);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

type FixedHasher = BuildHasherDefault<CellHasher>;

/// Who pressed a cell last, and when along its own travel: a wheel tells its own fresh track
/// (the rear of its contact, which Wong and Reece's distribution covers) from an older rut.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Presser {
    /// The wheel (a leg's index).
    pub wheel: u8,
    /// How far the wheel had rolled over the ground when it pressed the cell (m).
    pub travel: f64,
}

/// One cell: its plastic sinkage (m) and who made it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RutCell {
    /// The plastic sinkage below the original surface (m).
    pub depth: f64,
    /// The wheel that last pressed it deeper.
    pub by: Presser,
}

/// The ruts: the plastic sinkage of each touched cell (m).
#[derive(Clone, Debug, Default)]
pub struct RutGrid {
    cells: HashMap<(i32, i32), RutCell, FixedHasher>,
}

fn cell(x: f64, y: f64) -> (i32, i32) {
    ((x / RUT_CELL).floor() as i32, (y / RUT_CELL).floor() as i32)
}

impl RutGrid {
    /// The plastic sinkage at (x, y) (m): 0 on soil no wheel has pressed.
    pub fn sinkage_at(&self, x: f64, y: f64) -> f64 {
        self.cells.get(&cell(x, y)).map_or(0.0, |c| c.depth)
    }

    /// The cell at (x, y), if pressed.
    pub fn cell_at(&self, x: f64, y: f64) -> Option<RutCell> {
        self.cells.get(&cell(x, y)).copied()
    }

    /// The centre of the cell that holds (x, y).
    pub fn cell_centre(x: f64, y: f64) -> (f64, f64) {
        let (i, j) = cell(x, y);
        ((i as f64 + 0.5) * RUT_CELL, (j as f64 + 0.5) * RUT_CELL)
    }

    /// Record that the soil at (x, y) has been pressed `depth` (m) below its original surface.
    pub fn press(&mut self, x: f64, y: f64, depth: f64, by: Presser) {
        if depth <= 0.0 {
            return;
        }
        let slot = self.cells.entry(cell(x, y)).or_default();
        if depth > slot.depth {
            *slot = RutCell { depth, by };
        }
    }

    /// How many cells have been pressed.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether no cell has been pressed.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Every pressed cell as (centre x, centre y, sinkage), sorted by cell.
    pub fn cells(&self) -> Vec<(f64, f64, f64)> {
        let mut keys: Vec<_> = self.cells.iter().map(|(&k, c)| (k, c.depth)).collect();
        keys.sort_by_key(|&(k, _)| k);
        keys.into_iter()
            .map(|((i, j), d)| ((i as f64 + 0.5) * RUT_CELL, (j as f64 + 0.5) * RUT_CELL, d))
            .collect()
    }

    /// A digest of every cell's bits, for determinism checks.
    pub fn digest(&self) -> u64 {
        use std::hash::Hash;
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for (x, y, d) in self.cells() {
            (x.to_bits(), y.to_bits(), d.to_bits()).hash(&mut h);
        }
        h.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cell_keeps_its_deepest_pressing() {
        let mut g = RutGrid::default();
        let by = Presser::default();
        assert_eq!(g.sinkage_at(1.0, 2.0), 0.0);
        g.press(1.001, 2.001, 0.02, by);
        g.press(1.005, 2.005, 0.01, by);
        assert_eq!(g.sinkage_at(1.009, 2.009), 0.02);
        assert_eq!(g.sinkage_at(1.021, 2.0), 0.0);
        g.press(-0.001, 0.0, 0.03, by);
        assert_eq!(g.sinkage_at(-0.019, 0.001), 0.03);
        assert_eq!(g.len(), 2);
    }
}
