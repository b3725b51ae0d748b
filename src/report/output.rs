//! The files a report writes: each whole or not at all ([`mammoth::output_file::write`]).

use anyhow::Context;

/// Write `text` to `path` (see [`mammoth::output_file::write`]).
pub fn write_file(path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    mammoth::output_file::write(path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Write the runs' results to `path` as one pretty JSON array (the reports' `*.json`).
pub fn write_results<'a>(
    path: &std::path::Path,
    results: impl IntoIterator<Item = &'a mammoth::scenario::RunResult>,
) -> anyhow::Result<()> {
    let results: Vec<&mammoth::scenario::RunResult> = results.into_iter().collect();
    write_file(path, &(serde_json::to_string_pretty(&results)? + "\n"))
}
