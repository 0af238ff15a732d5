//! Every command block in the README and in `docs/` still runs and prints
//! what the document shows.
//!
//! The rules (docs/README.md, "Command blocks", states them for writers):
//! - A fenced block whose info string starts with the word `sh` is a command
//!   block. Within it, after joining lines that end in `\`, a line that starts
//!   with `raygait ` or `cargo run --release -- ` is run, with the built binary
//!   in place of that prefix. Every other line (`cargo test`, `cargo install`,
//!   `pip ...`, comments) is set-up for the reader and is not run.
//! - More words after `sh`: `long` marks a block this test does not run (the
//!   document says how long it takes); `exit=N` expects every command of the
//!   block to exit with N (default 0).
//! - A ```` ```text ```` block right after a command block holds its output:
//!   every non-blank line of it that does not contain `...` must be a line of
//!   the block's stdout or stderr (trailing spaces ignored), so numbers must
//!   match to the digits shown. `...` marks an elision.
//! - The commands of one document run in order, in one temporary copy of
//!   `data/`, `problems/` and `tests/data/`, so outputs (`out/...`) land
//!   there and the repository stays clean.

use crate::common::{shipped, temp_dir};
use std::path::{Path, PathBuf};
use std::process::Command;

/// One command block and the output block after it.
#[derive(Debug)]
struct Block {
    /// Line of the opening fence (1-based).
    line: usize,
    /// Argument lists of the lines to run.
    commands: Vec<Vec<String>>,
    long: bool,
    exit: i32,
    expected: Option<Vec<String>>,
}

/// Splits one command line into words: single and double quotes, `#`
/// comments. Shell operators are refused, since the runner has no shell.
fn words(line: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut in_word = false;
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        match c {
            '\'' | '"' => {
                in_word = true;
                loop {
                    match chars.next() {
                        Some(q) if q == c => break,
                        Some(q) => cur.push(q),
                        None => return Err(format!("unclosed quote in `{line}`")),
                    }
                }
            }
            '#' if !in_word => break,
            '|' | '>' | '<' | '&' | ';' | '$' | '`' | '*' => {
                return Err(format!(
                    "`{c}` needs a shell, which the runner has not: `{line}`"
                ))
            }
            c if c.is_whitespace() => {
                if in_word {
                    out.push(std::mem::take(&mut cur));
                    in_word = false;
                }
            }
            c => {
                in_word = true;
                cur.push(c);
            }
        }
    }
    if in_word {
        out.push(cur);
    }
    Ok(out)
}

/// The command blocks of a Markdown document.
fn blocks(text: &str) -> Result<Vec<Block>, String> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out: Vec<Block> = Vec::new();
    let mut i = 0;
    // Index in `out` of the command block that the next text block may follow.
    let mut last_command: Option<usize> = None;
    while i < lines.len() {
        let Some(info) = lines[i].trim_start().strip_prefix("```") else {
            if !lines[i].trim().is_empty() {
                last_command = None;
            }
            i += 1;
            continue;
        };
        let open = i;
        let mut body = Vec::new();
        i += 1;
        while i < lines.len() && !lines[i].trim_start().starts_with("```") {
            body.push(lines[i]);
            i += 1;
        }
        i += 1;
        let mut info = info.split_whitespace();
        match info.next() {
            Some("sh") => {
                let mut block = Block {
                    line: open + 1,
                    commands: Vec::new(),
                    long: false,
                    exit: 0,
                    expected: None,
                };
                for w in info {
                    if w == "long" {
                        block.long = true;
                    } else if let Some(n) = w.strip_prefix("exit=") {
                        block.exit = n
                            .parse()
                            .map_err(|_| format!("line {}: bad `{w}`", open + 1))?;
                    } else {
                        return Err(format!("line {}: unknown fence word `{w}`", open + 1));
                    }
                }
                let mut joined = String::new();
                for l in &body {
                    match l.strip_suffix('\\') {
                        Some(part) => {
                            joined.push_str(part);
                            joined.push(' ');
                            continue;
                        }
                        None => joined.push_str(l),
                    }
                    let line = std::mem::take(&mut joined);
                    let t = line.trim();
                    let rest = t
                        .strip_prefix("raygait ")
                        .or_else(|| t.strip_prefix("cargo run --release -- "));
                    if let Some(rest) = rest {
                        block
                            .commands
                            .push(words(rest).map_err(|e| format!("line {}: {e}", open + 1))?);
                    }
                }
                out.push(block);
                last_command = Some(out.len() - 1);
            }
            Some("text") => {
                if let Some(k) = last_command.take() {
                    out[k].expected = Some(body.iter().map(|l| l.trim_end().to_string()).collect());
                }
            }
            _ => last_command = None,
        }
    }
    Ok(out)
}

/// Runs the blocks of `text` in `cwd` with the binary `bin`; returns one
/// message per failure (empty when the document holds).
fn check(text: &str, name: &str, bin: &Path, cwd: &Path) -> Vec<String> {
    let blocks = match blocks(text) {
        Ok(b) => b,
        Err(e) => return vec![format!("{name}: {e}")],
    };
    let mut failures = Vec::new();
    for b in blocks.iter().filter(|b| !b.long) {
        let mut stdout = String::new();
        let mut stderr = String::new();
        for args in &b.commands {
            let out = Command::new(bin)
                .args(args)
                .current_dir(cwd)
                .output()
                .expect("run raygait");
            let code = out.status.code().unwrap_or(-1);
            let err = String::from_utf8_lossy(&out.stderr);
            if code != b.exit {
                failures.push(format!(
                    "{name}:{}: `raygait {}` exited {code}, the document expects {}\n{err}",
                    b.line,
                    args.join(" "),
                    b.exit
                ));
            }
            stdout.push_str(&String::from_utf8_lossy(&out.stdout));
            stderr.push_str(&err);
        }
        let Some(expected) = &b.expected else {
            continue;
        };
        let got: Vec<&str> = stdout
            .lines()
            .chain(stderr.lines())
            .map(str::trim_end)
            .collect();
        for want in expected {
            if want.trim().is_empty() || want.contains("...") {
                continue;
            }
            if !got.contains(&want.as_str()) {
                failures.push(format!(
                    "{name}:{}: the output lacks the line the document shows:\n  {want}\nstdout:\n{stdout}stderr:\n{stderr}",
                    b.line
                ));
            }
        }
    }
    failures
}

/// The README and every Markdown file in docs/.
fn documents() -> Vec<PathBuf> {
    let mut docs = vec![shipped("README.md")];
    let mut more: Vec<PathBuf> = std::fs::read_dir(shipped("docs"))
        .expect("docs/")
        .map(|e| e.expect("docs entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    more.sort();
    docs.extend(more);
    docs
}

/// A working folder with copies of what the documents' commands read.
fn workspace(name: &str) -> PathBuf {
    let dir = temp_dir(name);
    for d in ["data", "problems", "tests/data"] {
        crate::common::copy_tree(&shipped(d), &dir.join(d));
    }
    dir
}

#[test]
fn every_documented_command_runs_and_prints_what_the_docs_show() {
    let bin = Path::new(env!("CARGO_BIN_EXE_raygait"));
    let docs = documents();
    assert!(docs.len() > 5, "docs/ holds the manual");
    let failures: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = docs
            .iter()
            .enumerate()
            .map(|(i, doc)| {
                s.spawn(move || {
                    let text = std::fs::read_to_string(doc).expect("read document");
                    let name = doc
                        .strip_prefix(shipped(""))
                        .unwrap_or(doc)
                        .display()
                        .to_string();
                    let cwd = workspace(&format!("docs-{i}"));
                    let f = check(&text, &name, bin, &cwd);
                    let _ = std::fs::remove_dir_all(&cwd);
                    f
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("document check"))
            .collect()
    });
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

const MADE_UP: &str = "\
Set-up lines are not run:

```sh
cargo test --release
cargo install --path .
```

A command that works, with its output:

```sh
raygait skeleton info --skeleton data/skeletons/cownose.csv
```

```text
...
```

A long block is not run:

```sh long
raygait no-such-command
```
";

#[test]
fn the_docs_runner_fails_on_a_failing_command_or_a_changed_output() {
    let bin = Path::new(env!("CARGO_BIN_EXE_raygait"));
    let cwd = workspace("docs-runner");
    assert_eq!(
        check(MADE_UP, "made-up.md", bin, &cwd),
        Vec::<String>::new()
    );

    let failing = "```sh\nraygait simulate --skeleton missing.csv --theta-max 1 --nc 0 --ns 0 --delta 0\n```\n";
    let f = check(failing, "failing.md", bin, &cwd);
    assert_eq!(f.len(), 1, "{f:?}");
    assert!(
        f[0].contains("failing.md:1:") && f[0].contains("exited 1"),
        "{f:?}"
    );
    let expected_failure = failing.replacen("```sh", "```sh exit=1", 1);
    assert!(check(&expected_failure, "x.md", bin, &cwd).is_empty());

    let changed = "```sh\nraygait simulate --skeleton data/skeletons/cownose.csv \\\n  --theta-max 1.45 --nc 0.2 --ns 0.2 --delta 0.5\n```\n\n```text\npeak strain: 9.817% (link radial 15-16, joint 22)\npeak strain: 9.818% (link radial 15-16, joint 22)\n```\n";
    let f = check(changed, "changed.md", bin, &cwd);
    assert_eq!(f.len(), 1, "{f:?}");
    assert!(f[0].contains("9.818%"), "{f:?}");

    assert!(words("raygait fit > out.txt").is_err());
    assert_eq!(
        words(r#"a 'b c' "d" # e"#).unwrap(),
        vec!["a".to_string(), "b c".into(), "d".into()]
    );
    let _ = std::fs::remove_dir_all(&cwd);
}
