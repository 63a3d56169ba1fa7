//! The shell examples of README.md and docs/*.md, checked.
//!
//! Every fenced shell block of those files carries one of three markings in its info string:
//!
//! - ```` ```sh,runnable ````: run by [`runnable_blocks_run`] (each block should finish in
//!   well under 20 s with the release build);
//! - ```` ```sh,runnable-slow ````: run only by the ignored [`slow_runnable_blocks_run`]
//!   (`cargo test --release --test it -- --ignored doc_commands::slow_runnable_blocks_run`);
//! - ```` ```sh,no-run ````: never run; the line right above the block is an HTML comment
//!   `<!-- no-run: reason -->` saying why (two hosts, root, a second terminal, a server that
//!   waits for a client, a benchmark).
//!
//! [`every_shell_block_is_marked`] fails on a ```` ```sh ````, ```` ```bash ````,
//! ```` ```console ```` block without a marking, on a bare ```` ``` ```` block that looks like
//! commands, and on a no-run block without its reason.
//!
//! How a runnable block runs: the whole block is one `bash -e` script (so a heredoc or a
//! background loop and its `wait` work across lines), with `cargo run --release --` (and a
//! bare `cargo run --release`) rewritten to `cpsloop`, and the directory of the `cpsloop`
//! binary this test was built with (it holds the role binaries `cpsloop-plant`, … too) first
//! on `PATH`. Its working directory is a fresh temporary directory holding a copy of the
//! repository's `scenarios/` and `examples/`, so that relative paths like
//! `scenarios/order3.toml` resolve while every output (`out/…`, `run.mcap`) lands in the
//! temporary directory, never in the repository. The script runs in a process group of its
//! own, which is ended when the script has ended (or timed out), so a loop a block left in
//! the background does not outlive the test. A block that fails is reported with its file,
//! line, exit status and stderr.
//!
//! The blocks are a user's commands: fixed loop ids (`--loop demo`), full-length runs,
//! studies on every CPU. Both tests that run them hold the machine alone
//! ([`crate::support::alone_on_the_machine`]), so no other test's loop runs beside them.

use std::fs::File;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What a fenced block is, from its info string (and, for a bare fence, its text).
#[derive(Debug, Clone, PartialEq, Eq)]
enum Kind {
    /// `sh,runnable`: run by the fast test.
    Runnable,
    /// `sh,runnable-slow`: run by the ignored test.
    RunnableSlow,
    /// `sh,no-run`, with the reason from the `<!-- no-run: reason -->` line above it.
    NoRun { reason: Option<String> },
    /// A shell block (or a bare block that looks like commands) without a marking.
    Unmarked,
    /// Not commands: `toml`, `json`, `text`, or a bare block of something else.
    Other,
}

/// One fenced block of a markdown file.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Block {
    /// 1-based line of the opening fence.
    line: usize,
    kind: Kind,
    /// The block's lines, without the fences and without the fence's indentation.
    text: String,
}

const SHELL_LANGS: [&str; 5] = ["sh", "bash", "console", "shell", "zsh"];

/// First words that make a bare ```` ``` ```` block read as commands.
const COMMAND_WORDS: [&str; 20] = [
    "cpsloop", "cargo", "./", "target/", "sudo", "ip", "iox2", "pip", "python", "bash", "sh",
    "docs/", "nice", "chrt", "ulimit", "export", "cd", "git", "mdbook", "tc",
];

fn looks_like_commands(text: &str) -> bool {
    text.lines().any(|line| {
        let line = line.trim();
        let line = line.strip_prefix("$ ").unwrap_or(line);
        if line.is_empty() || line.starts_with('#') {
            return false;
        }
        // Skip leading environment assignments (`RUST_LOG=info cpsloop …`).
        let Some(word) = line.split_whitespace().find(|w| !w.contains('=')) else {
            return false;
        };
        COMMAND_WORDS.iter().any(|c| {
            if c.ends_with('/') {
                word.starts_with(c)
            } else {
                word == *c || word.starts_with(&format!("{c}-"))
            }
        })
    })
}

/// The fence of a line: its indentation, the number of backticks and the info string.
fn fence(line: &str) -> Option<(usize, usize, &str)> {
    let indent = line.len() - line.trim_start().len();
    let rest = &line[indent..];
    let ticks = rest.chars().take_while(|&c| c == '`').count();
    (ticks >= 3).then(|| (indent, ticks, rest[ticks..].trim()))
}

fn classify(info: &str, text: &str, above: &str) -> Kind {
    let mut parts = info.split(',').map(str::trim);
    let lang = parts.next().unwrap_or("");
    let marks: Vec<&str> = parts.collect();
    let shell = SHELL_LANGS.contains(&lang);
    if !shell && !lang.is_empty() {
        return Kind::Other;
    }
    if marks.contains(&"runnable") {
        Kind::Runnable
    } else if marks.contains(&"runnable-slow") {
        Kind::RunnableSlow
    } else if marks.contains(&"no-run") {
        let reason = above
            .trim()
            .strip_prefix("<!--")
            .and_then(|c| c.strip_suffix("-->"))
            .and_then(|c| c.trim().strip_prefix("no-run:"))
            .map(|r| r.trim().to_string())
            .filter(|r| !r.is_empty());
        Kind::NoRun { reason }
    } else if shell || looks_like_commands(text) {
        Kind::Unmarked
    } else {
        Kind::Other
    }
}

/// Every fenced block of a markdown text, with the line of its opening fence and its kind.
/// An unclosed fence runs to the end of the text (as markdown renders it).
fn blocks(markdown: &str) -> Vec<Block> {
    let lines: Vec<&str> = markdown.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let Some((indent, ticks, info)) = fence(lines[i]) else {
            i += 1;
            continue;
        };
        let start = i;
        let mut body = Vec::new();
        i += 1;
        while i < lines.len() {
            if let Some((_, t, rest)) = fence(lines[i]) {
                if t >= ticks && rest.is_empty() {
                    break;
                }
            }
            let l = lines[i];
            let strip = l.len() - l.trim_start().len();
            body.push(&l[strip.min(indent)..]);
            i += 1;
        }
        i += 1; // the closing fence
        let text = body.join("\n");
        let above = if start > 0 { lines[start - 1] } else { "" };
        out.push(Block {
            line: start + 1,
            kind: classify(info, &text, above),
            text,
        });
    }
    out
}

/// The block as the test runs it: `cargo run --release --` and a bare `cargo run --release`
/// become `cpsloop`.
fn rewrite(text: &str) -> String {
    const CARGO_RUN: &str = "cargo run --release";
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find(CARGO_RUN) {
        out.push_str(&rest[..at]);
        out.push_str("cpsloop");
        rest = &rest[at + CARGO_RUN.len()..];
        if let Some(after) = rest.strip_prefix(" --") {
            if after.is_empty() || after.starts_with(char::is_whitespace) {
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and docs/*.md, with their paths relative to the repository.
fn doc_files() -> Vec<(String, String)> {
    let mut paths = vec![repo().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(repo().join("docs"))
        .expect("reading docs/")
        .map(|e| e.expect("a docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    paths.extend(docs);
    paths
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p)
                .unwrap_or_else(|e| panic!("reading {}: {e}", p.display()));
            let name = p.strip_prefix(repo()).unwrap_or(&p).display().to_string();
            (name, text)
        })
        .collect()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap_or_else(|e| panic!("creating {}: {e}", to.display()));
    for entry in std::fs::read_dir(from).unwrap_or_else(|e| panic!("{}: {e}", from.display())) {
        let entry = entry.expect("a directory entry");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("a file type").is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target)
                .unwrap_or_else(|e| panic!("copying {}: {e}", entry.path().display()));
        }
    }
}

/// Ends the block's process group (what it left in the background too): SIGTERM, and SIGKILL
/// for what is still there after a grace of 300 ms.
fn end_group(pid: u32) {
    let group = -(pid as libc::pid_t);
    unsafe {
        libc::kill(group, libc::SIGTERM);
    }
    // SAFETY: signal 0 only asks whether a process of the group exists.
    let gone = || unsafe { libc::kill(group, 0) } != 0;
    crate::support::wait_for(Duration::from_millis(300), gone);
    unsafe {
        libc::kill(group, libc::SIGKILL);
    }
}

/// Runs one block as described in the module's documentation; `Err` says why it failed.
fn run_block(block: &Block, limit: Duration) -> Result<Duration, String> {
    let work = tempfile::tempdir().expect("a temporary directory");
    for dir in ["scenarios", "examples"] {
        if repo().join(dir).is_dir() {
            copy_dir(&repo().join(dir), &work.path().join(dir));
        }
    }
    let logs = tempfile::tempdir().expect("a temporary directory");
    let stdout = logs.path().join("stdout");
    let stderr = logs.path().join("stderr");
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_cpsloop"))
        .parent()
        .expect("the directory of the cpsloop binary")
        .to_path_buf();
    let path = match std::env::var_os("PATH") {
        Some(p) => {
            let mut dirs = vec![bin_dir];
            dirs.extend(std::env::split_paths(&p));
            std::env::join_paths(dirs).expect("a PATH")
        }
        None => bin_dir.into_os_string(),
    };
    let started = Instant::now();
    let mut child = Command::new("bash")
        .arg("-e")
        .arg("-c")
        .arg(rewrite(&block.text))
        .current_dir(work.path())
        .env("PATH", path)
        .stdin(Stdio::null())
        .stdout(File::create(&stdout).expect("a stdout file"))
        .stderr(File::create(&stderr).expect("a stderr file"))
        .process_group(0)
        .spawn()
        .map_err(|e| format!("starting bash: {e}"))?;
    let status = loop {
        if let Some(status) = child.try_wait().expect("waiting for bash") {
            break Some(status);
        }
        if started.elapsed() > limit {
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let took = started.elapsed();
    end_group(child.id());
    let _ = child.wait();
    let tail = |p: &Path| {
        let text = std::fs::read_to_string(p).unwrap_or_default();
        let lines: Vec<&str> = text.lines().collect();
        lines[lines.len().saturating_sub(40)..].join("\n")
    };
    match status {
        Some(s) if s.success() => Ok(took),
        Some(s) => Err(format!(
            "{s} after {took:.1?}\n--- stderr:\n{}\n--- stdout:\n{}",
            tail(&stderr),
            tail(&stdout)
        )),
        None => Err(format!(
            "still running after {limit:?} (ended)\n--- stderr:\n{}",
            tail(&stderr)
        )),
    }
}

fn run_blocks(kind: Kind, limit: Duration) {
    let mut failures = Vec::new();
    let mut ran = 0;
    for (file, text) in doc_files() {
        for block in blocks(&text).into_iter().filter(|b| b.kind == kind) {
            ran += 1;
            match run_block(&block, limit) {
                Ok(took) => eprintln!("ok {file}:{} in {took:.1?}", block.line),
                Err(why) => failures.push(format!(
                    "{file}:{}: {why}\n--- block:\n{}",
                    block.line, block.text
                )),
            }
        }
    }
    assert!(ran > 0, "no {kind:?} block in README.md or docs/*.md");
    assert!(
        failures.is_empty(),
        "{} of {ran} {kind:?} blocks failed:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

#[test]
fn every_shell_block_is_marked() {
    let mut problems = Vec::new();
    for (file, text) in doc_files() {
        for block in blocks(&text) {
            match block.kind {
                Kind::Unmarked => problems.push(format!(
                    "{file}:{}: a shell block without `sh,runnable`, `sh,runnable-slow` or \
                     `sh,no-run`",
                    block.line
                )),
                Kind::NoRun { reason: None } => problems.push(format!(
                    "{file}:{}: a no-run block without `<!-- no-run: reason -->` on the line \
                     above it",
                    block.line
                )),
                _ => {}
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The budget is 20 s a block on an idle machine; the limit leaves room for a loaded one.
#[test]
fn runnable_blocks_run() {
    let _machine = crate::support::alone_on_the_machine();
    run_blocks(Kind::Runnable, Duration::from_secs(90));
}

#[test]
#[ignore = "long studies; run by docs/reproduce.sh"]
fn slow_runnable_blocks_run() {
    let _machine = crate::support::alone_on_the_machine();
    run_blocks(Kind::RunnableSlow, Duration::from_secs(60 * 60));
}

#[cfg(test)]
mod extraction {
    use super::*;

    #[test]
    fn kinds_come_from_the_info_string() {
        let md = "text\n```sh,runnable\ncpsloop sim\n```\n\n```sh,runnable-slow\ncpsloop resilience\n```\n<!-- no-run: needs root -->\n```sh,no-run\nsudo x\n```\n```toml\na = 1\n```\n";
        let b = blocks(md);
        let kinds: Vec<Kind> = b.iter().map(|b| b.kind.clone()).collect();
        assert_eq!(
            kinds,
            vec![
                Kind::Runnable,
                Kind::RunnableSlow,
                Kind::NoRun {
                    reason: Some("needs root".into())
                },
                Kind::Other
            ]
        );
        assert_eq!(b[0].line, 2);
        assert_eq!(b[0].text, "cpsloop sim");
        assert_eq!(b[2].line, 10);
    }

    #[test]
    fn unmarked_shell_and_reasonless_no_run_are_found() {
        let md = "```bash\nls\n```\n\n```sh,no-run\ncpsloop run\n```\n";
        let b = blocks(md);
        assert_eq!(b[0].kind, Kind::Unmarked);
        assert_eq!(b[1].kind, Kind::NoRun { reason: None });
        let comment_not_right_above = "<!-- no-run: x -->\n\n```sh,no-run\ncpsloop run\n```\n";
        assert_eq!(
            blocks(comment_not_right_above)[0].kind,
            Kind::NoRun { reason: None }
        );
    }

    #[test]
    fn a_bare_block_is_commands_only_when_it_reads_so() {
        let md = "```\ncpsloop run --loop demo\n```\n```\nCargo.toml   workspace\n```\n```\nRUST_LOG=info ./target/release/cpsloop sim\n```\n```\n# a comment\nrecorded 5 steps\n```\n";
        let kinds: Vec<Kind> = blocks(md).into_iter().map(|b| b.kind).collect();
        assert_eq!(
            kinds,
            vec![Kind::Unmarked, Kind::Other, Kind::Unmarked, Kind::Other]
        );
    }

    #[test]
    fn indented_fences_in_list_items() {
        let md = "- item:\n  ```sh,runnable\n  cpsloop run &\n  wait\n  ```\n- next\n";
        let b = blocks(md);
        assert_eq!(b.len(), 1);
        assert_eq!(b[0].kind, Kind::Runnable);
        assert_eq!(b[0].text, "cpsloop run &\nwait");
    }

    #[test]
    fn a_longer_fence_holds_a_shorter_one() {
        let md = "````text\n```sh\nx\n```\n````\n```sh,runnable\ny\n```\n";
        let b = blocks(md);
        assert_eq!(b.len(), 2);
        assert_eq!(b[0].kind, Kind::Other);
        assert_eq!(b[1].text, "y");
        assert_eq!(b[1].line, 6);
    }

    #[test]
    fn an_unclosed_fence_runs_to_the_end() {
        let b = blocks("```sh,runnable\ncpsloop sim\n");
        assert_eq!(b.len(), 1);
        assert_eq!(b[0].text, "cpsloop sim");
    }

    #[test]
    fn cargo_run_becomes_cpsloop() {
        assert_eq!(rewrite("cargo run --release"), "cpsloop");
        assert_eq!(
            rewrite("cargo run --release -- sim --steps 5"),
            "cpsloop sim --steps 5"
        );
        assert_eq!(
            rewrite("cargo run --release   # default"),
            "cpsloop   # default"
        );
        assert_eq!(rewrite("a\ncargo run --release --\nb"), "a\ncpsloop\nb");
        assert_eq!(
            rewrite("cargo run --release --steps 5"),
            "cpsloop --steps 5"
        );
        assert_eq!(rewrite("cpsloop sim"), "cpsloop sim");
    }
}
