//! `mammoth run --map-out FILE.ply|FILE.pcd`: the controller's terrain map at the end of the run
//! as a point cloud that CloudCompare, Open3D and PCL open. Each point is a voxel's mean, in the
//! map's frame (the controller's track: x, y along the world's, z its own datum; see
//! `map_height_offset_m`). ASCII PLY 1.0 or ASCII PCD 0.7, chosen by the extension: both formats
//! are a header and a line per point, so they are written here rather than through a crate.

use std::fmt::Write as _;
use std::path::Path;

use mammoth::scenario::run_loop::{CycleView, Observer};

/// The point-cloud formats `--map-out` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CloudFormat {
    /// Stanford PLY, ASCII.
    Ply,
    /// PCL's PCD, ASCII.
    Pcd,
}

impl CloudFormat {
    /// The format a file's extension names.
    pub fn of(path: &Path) -> Result<Self, String> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("ply") => Ok(Self::Ply),
            Some(e) if e.eq_ignore_ascii_case("pcd") => Ok(Self::Pcd),
            _ => Err(format!(
                "--map-out {}: the file must end in .ply or .pcd",
                path.display()
            )),
        }
    }

    /// `points` in this format, with `comment` in the header.
    pub fn encode(self, points: &[[f64; 3]], comment: &str) -> String {
        let mut out = String::with_capacity(40 * points.len() + 256);
        let n = points.len();
        match self {
            Self::Ply => {
                let _ = write!(
                    out,
                    "ply\nformat ascii 1.0\ncomment {comment}\nelement vertex {n}\n\
                     property float x\nproperty float y\nproperty float z\nend_header\n"
                );
            }
            Self::Pcd => {
                let _ = write!(
                    out,
                    "# .PCD v0.7 - {comment}\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n\
                     COUNT 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\n\
                     DATA ascii\n"
                );
            }
        }
        for [x, y, z] in points {
            let _ = writeln!(out, "{x:.4} {y:.4} {z:.4}");
        }
        out
    }
}

/// Keeps the controller's terrain map as it was at the run's last cycle: a copy each simulated
/// second, and every cycle once the run is near its end (its duration, or its task done).
pub struct MapSnapshot {
    duration: f64,
    taken_at: Option<f64>,
    /// The map's points at the last copy.
    pub points: Vec<[f64; 3]>,
}

impl MapSnapshot {
    /// For a run of `duration` (s).
    pub fn new(duration: f64) -> Self {
        Self {
            duration,
            taken_at: None,
            points: Vec::new(),
        }
    }
}

impl Observer for MapSnapshot {
    fn cycle(&mut self, view: &CycleView) {
        let Some(mapper) = view.controller.mapper() else {
            return;
        };
        let cycle = view.controller.config().cycle;
        let ending = view.controller.status().done || view.time + 1.5 * cycle >= self.duration;
        if ending || self.taken_at.is_none_or(|t| view.time - t >= 1.0) {
            self.taken_at = Some(view.time);
            self.points = mapper.map().points().collect();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_formats_carry_every_point_under_a_header_that_counts_them() {
        let points = [[1.0, 2.0, 0.15], [1.02, 2.0, 0.149]];
        let ply = CloudFormat::Ply.encode(&points, "test");
        assert!(ply.starts_with("ply\nformat ascii 1.0\n"));
        assert!(ply.contains("element vertex 2\n"));
        assert!(ply.ends_with("end_header\n1.0000 2.0000 0.1500\n1.0200 2.0000 0.1490\n"));
        let pcd = CloudFormat::Pcd.encode(&points, "test");
        assert!(pcd.contains("WIDTH 2\nHEIGHT 1\n") && pcd.contains("POINTS 2\nDATA ascii\n"));
        assert_eq!(
            CloudFormat::of(Path::new("a.PLY")).unwrap(),
            CloudFormat::Ply
        );
        assert!(CloudFormat::of(Path::new("a.xyz")).is_err());
    }
}
