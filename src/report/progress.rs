//! Progress of a benchmark: a bar on a terminal, and otherwise (CI logs, batch jobs, `nohup`)
//! a line on standard error every twentieth of the runs.

use std::io::IsTerminal as _;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Counts finished runs and shows them.
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    done: AtomicUsize,
    started: Instant,
}

impl Progress {
    /// Progress over `total` runs, from now.
    pub fn new(total: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(total as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} runs, {elapsed} [{eta} left]",
                )
                .expect("a valid template"),
            );
            bar
        });
        Self {
            bar,
            total,
            done: AtomicUsize::new(0),
            started: Instant::now(),
        }
    }

    /// One more run has finished.
    pub fn finished_one(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.bar {
            Some(bar) => bar.inc(1),
            None => {
                if let Some(line) = line_at(done, self.total, self.started.elapsed().as_secs()) {
                    eprintln!("{line}");
                }
            }
        }
    }

    /// Clear the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// The line for `done` of `total` runs after `elapsed_s`, if one is due: at every twentieth
/// of the runs and at the last.
fn line_at(done: usize, total: usize, elapsed_s: u64) -> Option<String> {
    let every = (total / 20).max(1);
    (done.is_multiple_of(every) || done == total).then(|| {
        format!(
            "{done}/{total} runs ({:.0} %), {}:{:02} elapsed",
            100.0 * done as f64 / total.max(1) as f64,
            elapsed_s / 60,
            elapsed_s % 60
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_every_twentieth_and_at_the_end() {
        let due: Vec<usize> = (1..=1350)
            .filter(|&d| line_at(d, 1350, 0).is_some())
            .collect();
        assert_eq!(due.len(), 21);
        assert_eq!(due[0], 67);
        assert_eq!(*due.last().unwrap(), 1350);
        assert_eq!(
            line_at(500, 1000, 754).unwrap(),
            "500/1000 runs (50 %), 12:34 elapsed"
        );
        // Fewer runs than twenty: a line per run.
        assert_eq!((1..=3).filter(|&d| line_at(d, 3, 0).is_some()).count(), 3);
    }
}
