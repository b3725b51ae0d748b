//! Shared by the integration tests: `mammoth serve` in its own process, and runs two at a time.

#![allow(dead_code)] // each test binary uses its own part

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStderr, Command, Stdio};

/// A file of the repository.
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A scratch directory of this test process, `mammoth-<area>-<name>-<pid>`.
pub fn temp_dir(area: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mammoth-{area}-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `mammoth ARGS...`, the built binary, run to its end.
pub fn mammoth(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(args)
        .output()
        .unwrap()
}

/// Where `python3` finds `module`: `None` when it imports it as it is (`.ci/run` installs the
/// tests' packages), else a directory under the build's test scratch into which `spec` (a pip
/// requirement) is installed once, for `PYTHONPATH`.
pub fn python_path_for(module: &str, spec: &str) -> Option<PathBuf> {
    let imports = |path: Option<&Path>| {
        let mut c = Command::new("python3");
        c.args(["-c", &format!("import {module}")]);
        if let Some(p) = path {
            c.env("PYTHONPATH", p);
        }
        c.output().is_ok_and(|o| o.status.success())
    };
    if imports(None) {
        return None;
    }
    let target = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python");
    if !imports(Some(&target)) {
        let out = Command::new("python3")
            .args(["-m", "pip", "install", "--quiet", "--target"])
            .arg(&target)
            .arg(spec)
            .output()
            .expect("python3 and pip");
        assert!(
            out.status.success(),
            "pip install {spec}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Some(target)
}

/// `mammoth serve` in its own process, killed when dropped.
pub struct Server {
    child: Child,
    /// Its rotary manager's address.
    pub addr: SocketAddr,
    /// Its standard error, after the line with the address.
    pub stderr: BufReader<ChildStderr>,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Server {
    /// `mammoth serve --bind BIND ARGS...`, once it is listening.
    pub fn start(bind: &str, args: &[&str]) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mammoth"))
            .args(["serve", "--bind", bind])
            .args(args)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stderr = BufReader::new(child.stderr.take().unwrap());
        let mut line = String::new();
        stderr.read_line(&mut line).unwrap();
        // "mammoth serve: rotary manager on 127.0.0.1:PORT, linear manager on ..."
        let addr = line
            .split("rotary manager on ")
            .nth(1)
            .and_then(|rest| rest.split(',').next())
            .and_then(|a| a.parse().ok())
            .unwrap_or_else(|| panic!("no address in {line:?}"));
        Self {
            child,
            addr,
            stderr,
        }
    }

    /// `mammoth serve` for `scenario` at `speed` times real time on free ports, exiting a second
    /// after its client goes quiet.
    pub fn for_scenario(scenario: &Path, speed: f64) -> Self {
        let speed = speed.to_string();
        let scenario = scenario.to_str().unwrap();
        Self::start(
            "127.0.0.1:0",
            &[
                "--speed",
                &speed,
                "--idle-exit",
                "1",
                "--scenario",
                scenario,
            ],
        )
    }

    /// Run options for a client of this server at `speed` (the speed it was started with).
    pub fn run_options(&self, speed: f64) -> mammoth::scenario::RunOptions {
        mammoth::scenario::RunOptions {
            link: Some(mammoth::scenario::LinkSpec::Udp(self.addr)),
            speed: Some(speed),
            ..mammoth::scenario::RunOptions::default()
        }
    }

    /// Send the server process `signal` (`INT`, `TERM`).
    pub fn signal(&self, signal: &str) {
        send_signal(self.child.id(), signal);
    }

    /// Wait (at most `limit`) for the process to exit, then its report's counters, its exit
    /// status and every line it wrote to standard error after its address.
    pub fn finish_and_exit(
        mut self,
        limit: std::time::Duration,
    ) -> (BTreeMap<String, u64>, std::process::ExitStatus, String) {
        // Waited for first, so that a server that never exits fails the test rather than
        // blocking it on a standard error that never closes (its few lines fit the pipe).
        let start = std::time::Instant::now();
        let status = loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                break status;
            }
            assert!(start.elapsed() < limit, "still running after {limit:?}");
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        let mut text = String::new();
        for line in (&mut self.stderr).lines() {
            text.push_str(&line.unwrap());
            text.push('\n');
        }
        (counters(&text), status, text)
    }

    /// Read standard error to the end of the run: the counters of its report (`accepted`,
    /// `corrupt`, ..., `sessions`, `watchdog stops`) and the true final (x, y).
    pub fn finish(mut self) -> (BTreeMap<String, u64>, (f64, f64)) {
        let mut counts = BTreeMap::new();
        let mut end = None;
        for line in (&mut self.stderr).lines() {
            let line = line.unwrap();
            counts.append(&mut counters(&line));
            if let Some(rest) = line.strip_prefix("mammoth serve: final pose x ") {
                let v: Vec<f64> = rest
                    .split_whitespace()
                    .filter_map(|w| w.parse().ok())
                    .collect();
                end = Some((v[0], v[1]));
                break;
            }
        }
        (counts, end.expect("the server printed no final pose"))
    }
}

/// Send process `pid` the signal `signal` (`INT`, `TERM`) with kill(1).
pub fn send_signal(pid: u32, signal: &str) {
    let status = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(pid.to_string())
        .status()
        .expect("kill(1)");
    assert!(status.success(), "kill -{signal} {pid}");
}

/// The counters of a `mammoth serve` report line in `text` ("... received: 12 accepted, 0
/// corrupt, ...; 1 sessions, 0 watchdog stops"), by name.
fn counters(text: &str) -> BTreeMap<String, u64> {
    let mut counts = BTreeMap::new();
    for line in text.lines() {
        if let Some(rest) = line.split("received: ").nth(1) {
            let rest = rest.replace(';', ",");
            for part in rest.split(", ") {
                let mut words = part.split_whitespace();
                if let Some(Ok(v)) = words.next().map(str::parse::<u64>) {
                    counts.insert(words.collect::<Vec<_>>().join(" "), v);
                }
            }
        }
    }
    counts
}

/// `work` on every item two at a time (CI has two cores): the even items on one thread, the odd
/// on the other; the results in the items' order.
pub fn two_at_a_time<T: Sync, R: Send>(items: &[T], work: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let (even, odd) = std::thread::scope(|s| {
        let half = |from: usize| {
            let work = &work;
            s.spawn(move || {
                items
                    .iter()
                    .skip(from)
                    .step_by(2)
                    .map(work)
                    .collect::<Vec<R>>()
            })
        };
        let (a, b) = (half(0), half(1));
        (a.join().unwrap(), b.join().unwrap())
    });
    let mut odd = odd.into_iter();
    even.into_iter()
        .flat_map(|r| std::iter::once(r).chain(odd.next()))
        .collect()
}
