//! The reports' worker pool: items run on `jobs` threads, a progress bar counts them, and the
//! results come back in the items' order.

use std::sync::Mutex;

use super::progress::Progress;

/// `jobs` or, when absent, every core.
pub fn jobs_or_cores(jobs: Option<u64>) -> usize {
    jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |j| j as usize,
    )
}

/// `work` on every item on `jobs` threads; the results in the items' order.
pub fn in_parallel<T: Send, R: Send>(
    items: Vec<T>,
    jobs: usize,
    work: impl Fn(T) -> R + Sync,
) -> Vec<R> {
    let progress = Progress::new(items.len());
    let queue = Mutex::new(items.into_iter().enumerate().collect::<Vec<_>>());
    let results: Mutex<Vec<(usize, R)>> = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| {
                loop {
                    let Some((i, item)) = queue.lock().expect("queue").pop() else {
                        break;
                    };
                    let r = work(item);
                    results.lock().expect("results").push((i, r));
                    progress.finished_one();
                }
            });
        }
    });
    progress.finish();
    let mut results = results.into_inner().expect("results");
    results.sort_by_key(|r| r.0);
    results.into_iter().map(|(_, r)| r).collect()
}
