//! The abstract problem's file: JSON that our planners (`mammoth plan --problem`) and the OMPL
//! peer (`benches/peers/ompl_peer.cpp`) both read, documented in docs/planning-problems.md.

use serde::{Deserialize, Serialize};

use super::{AxisBox, BoxProblem};
use crate::Problem;

/// The `format` every problem file names.
pub const BOX_PROBLEM_FORMAT: &str = "mammoth-box-problem/1";

/// Dimensions a problem may have.
const DIMENSIONS: std::ops::RangeInclusive<usize> = 2..=16;

/// The most obstacles a problem may have.
const MAX_OBSTACLES: usize = 100_000;

/// One obstacle of the file: the box [min, max].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleBox {
    /// Lower corner.
    pub min: Vec<f64>,
    /// Upper corner.
    pub max: Vec<f64>,
}

/// An abstract problem as written in its file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxProblemFile {
    /// [`BOX_PROBLEM_FORMAT`].
    pub format: String,
    /// A name, for logs and plots.
    pub name: String,
    /// The command that generated the file, if one did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<String>,
    /// The space's lower bound per dimension (n values, 2 <= n <= 16).
    pub lower: Vec<f64>,
    /// Its upper bound per dimension.
    pub upper: Vec<f64>,
    /// The start state.
    pub start: Vec<f64>,
    /// The goal state.
    pub goal: Vec<f64>,
    /// Motions are checked every `resolution` of their length at most (OMPL's state validity
    /// checking resolution is this over the space's maximum extent, its diagonal).
    pub resolution: f64,
    /// The obstacles (closed boxes).
    pub obstacles: Vec<ObstacleBox>,
}

/// What is wrong with a problem file: the field and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct BoxProblemError {
    /// The field (`obstacles[3].max`, `start`, ...), or `line L column C` for bad JSON.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

fn error(field: impl Into<String>, message: impl Into<String>) -> BoxProblemError {
    BoxProblemError {
        field: field.into(),
        message: message.into(),
    }
}

impl BoxProblemFile {
    /// Parse and check a problem file's text.
    pub fn parse(text: &str) -> Result<Self, BoxProblemError> {
        let file: Self = serde_json::from_str(text).map_err(|e| {
            error(
                format!("line {} column {}", e.line(), e.column()),
                e.to_string(),
            )
        })?;
        file.check()?;
        Ok(file)
    }

    /// The file's JSON text (one obstacle per line).
    pub fn to_json(&self) -> String {
        let mut s = String::from("{\n");
        s += &line("format", &self.format);
        s += &line("name", &self.name);
        if let Some(g) = &self.generator {
            s += &line("generator", g);
        }
        s += &line("lower", &self.lower);
        s += &line("upper", &self.upper);
        s += &line("start", &self.start);
        s += &line("goal", &self.goal);
        s += &line("resolution", &self.resolution);
        s += "  \"obstacles\": [";
        for (j, o) in self.obstacles.iter().enumerate() {
            s += if j == 0 { "\n    " } else { ",\n    " };
            s += &serde_json::to_string(o).expect("numbers serialise");
        }
        s += if self.obstacles.is_empty() {
            "]\n}\n"
        } else {
            "\n  ]\n}\n"
        };
        s
    }

    /// Every field within its range, every vector as long as the space's dimension, the
    /// start and the goal free.
    pub fn check(&self) -> Result<(), BoxProblemError> {
        if self.format != BOX_PROBLEM_FORMAT {
            return Err(error(
                "format",
                format!("`{}` is not `{BOX_PROBLEM_FORMAT}`", self.format),
            ));
        }
        let n = self.lower.len();
        if !DIMENSIONS.contains(&n) {
            return Err(error(
                "lower",
                format!(
                    "{n} dimensions; a problem has {} to {}",
                    DIMENSIONS.start(),
                    DIMENSIONS.end()
                ),
            ));
        }
        let vector = |field: &str, v: &[f64]| -> Result<(), BoxProblemError> {
            if v.len() != n {
                return Err(error(
                    field,
                    format!("{} values for a {n}-dimensional space", v.len()),
                ));
            }
            match v.iter().position(|x| !x.is_finite()) {
                Some(i) => Err(error(format!("{field}[{i}]"), "not a finite number")),
                None => Ok(()),
            }
        };
        vector("lower", &self.lower)?;
        vector("upper", &self.upper)?;
        if let Some(i) = (0..n).find(|&i| self.lower[i] >= self.upper[i]) {
            return Err(error(
                format!("upper[{i}]"),
                format!(
                    "{} is not above lower[{i}] = {}",
                    self.upper[i], self.lower[i]
                ),
            ));
        }
        vector("start", &self.start)?;
        vector("goal", &self.goal)?;
        let extent = self
            .lower
            .iter()
            .zip(&self.upper)
            .map(|(l, h)| (h - l).powi(2))
            .sum::<f64>()
            .sqrt();
        if !(self.resolution.is_finite() && self.resolution > 0.0 && self.resolution <= extent) {
            return Err(error(
                "resolution",
                format!(
                    "{} must be > 0 and at most the space's diagonal {extent}",
                    self.resolution
                ),
            ));
        }
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err(error(
                "obstacles",
                format!(
                    "{} obstacles; at most {MAX_OBSTACLES}",
                    self.obstacles.len()
                ),
            ));
        }
        for (j, o) in self.obstacles.iter().enumerate() {
            vector(&format!("obstacles[{j}].min"), &o.min)?;
            vector(&format!("obstacles[{j}].max"), &o.max)?;
            if let Some(i) = (0..n).find(|&i| o.min[i] > o.max[i]) {
                return Err(error(
                    format!("obstacles[{j}].max[{i}]"),
                    format!("{} is below min[{i}] = {}", o.max[i], o.min[i]),
                ));
            }
        }
        let problem = self.build();
        for (field, state) in [("start", &self.start), ("goal", &self.goal)] {
            if !problem.space().contains(state) {
                return Err(error(field, "outside the bounds"));
            }
            if let Some(j) = problem.obstacle_at(state) {
                return Err(error(field, format!("inside obstacles[{j}]")));
            }
        }
        Ok(())
    }

    /// The problem the file describes (checked by [`BoxProblemFile::parse`]).
    pub fn problem(&self) -> Result<BoxProblem, BoxProblemError> {
        self.check()?;
        Ok(self.build())
    }

    fn build(&self) -> BoxProblem {
        let obstacles: Vec<AxisBox> = self
            .obstacles
            .iter()
            .map(|o| AxisBox {
                min: o.min.clone(),
                max: o.max.clone(),
            })
            .collect();
        BoxProblem::new(
            &self.name,
            &self.lower,
            &self.upper,
            &obstacles,
            &self.start,
            &self.goal,
            self.resolution,
        )
    }
}

/// `  "key": value,` and a new line, the value on one line.
fn line<T: Serialize + ?Sized>(key: &str, value: &T) -> String {
    let value = serde_json::to_string(value).expect("numbers and strings serialise");
    format!("  \"{key}\": {value},\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> BoxProblemFile {
        BoxProblemFile {
            format: BOX_PROBLEM_FORMAT.into(),
            name: "square".into(),
            generator: None,
            lower: vec![0.0, 0.0],
            upper: vec![1.0, 1.0],
            start: vec![0.1, 0.1],
            goal: vec![0.9, 0.9],
            resolution: 0.01,
            obstacles: vec![ObstacleBox {
                min: vec![0.4, 0.0],
                max: vec![0.6, 0.8],
            }],
        }
    }

    #[test]
    fn a_file_round_trips_to_the_bit() {
        let f = square();
        let text = f.to_json();
        assert_eq!(BoxProblemFile::parse(&text).unwrap(), f);
        let mut g = f.clone();
        g.obstacles.clear();
        g.generator = Some("by hand".into());
        assert_eq!(BoxProblemFile::parse(&g.to_json()).unwrap(), g);
    }

    #[test]
    fn each_bad_field_is_named() {
        type Change = Box<dyn Fn(&mut BoxProblemFile)>;
        let cases: Vec<(Change, &str)> = vec![
            (Box::new(|f| f.format = "x".into()), "format"),
            (Box::new(|f| f.lower = vec![0.0]), "lower"),
            (Box::new(|f| f.upper = vec![1.0, 1.0, 1.0]), "upper"),
            (Box::new(|f| f.upper[1] = 0.0), "upper[1]"),
            (Box::new(|f| f.start = vec![0.1]), "start"),
            (Box::new(|f| f.goal[0] = f64::NAN), "goal[0]"),
            (Box::new(|f| f.goal = vec![0.5, 0.5]), "goal"),
            (Box::new(|f| f.start = vec![2.0, 0.5]), "start"),
            (Box::new(|f| f.resolution = 0.0), "resolution"),
            (
                Box::new(|f| f.obstacles[0].max = vec![0.6]),
                "obstacles[0].max",
            ),
            (
                Box::new(|f| f.obstacles[0].max[1] = -1.0),
                "obstacles[0].max[1]",
            ),
        ];
        for (change, field) in cases {
            let mut f = square();
            change(&mut f);
            let e = f.check().unwrap_err();
            assert_eq!(e.field, field, "{e}");
        }
        let e = BoxProblemFile::parse("{\n  \"format\": 3\n}").unwrap_err();
        assert_eq!(e.field, "line 2 column 13", "{e}");
        let e = BoxProblemFile::parse(&square().to_json().replace("\"name\"", "\"nmae\""));
        assert!(e.unwrap_err().message.contains("nmae"));
    }
}
