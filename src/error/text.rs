//! Input text in messages: TOML faults turned into input errors with their
//! line, and echoed text clipped so it cannot flood the terminal.

use std::path::Path;

use super::{Error, InputError};

/// An input error for a TOML document that failed to deserialize, with the
/// line of the fault. serde loses the position inside internally tagged
/// enums, so for an unknown field without a span the line is found by the
/// field's name.
pub fn toml_error(text: &str, file: &Path, e: &toml::de::Error) -> Error {
    let msg = e.message().trim();
    // serde words an unknown field as "unknown field `k`, expected ...".
    let unknown = msg
        .strip_prefix("unknown field `")
        .and_then(|rest| rest.split_once('`'));
    let line = e
        .span()
        .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
        .or_else(|| {
            let key = unknown?.0;
            text.lines()
                .position(|l| {
                    l.trim_start()
                        .strip_prefix(key)
                        .is_some_and(|rest| rest.trim_start().starts_with('='))
                })
                .map(|i| i + 1)
        });
    let json = text
        .trim_start_matches('\u{feff}')
        .trim_start()
        .starts_with('{');
    let what = unknown.map_or_else(
        || {
            if json {
                InputError::toml(format!(
                    "this looks like JSON, and the file is read as TOML (`key = value` lines, docs/reference-formats.md): {}",
                    clip(msg)
                ))
            } else {
                InputError::toml(clip(msg))
            }
        },
        |(key, rest)| InputError::UnknownKey {
            key: clip(key),
            allowed: rest
                .trim_start_matches(',')
                .trim()
                .trim_start_matches("expected one of ")
                .trim_start_matches("expected ")
                .to_string(),
        },
    );
    Error::input(file, line, what)
}

/// Input text echoed in a message, cut at [`CLIP`] characters (with the
/// full length said) and with control characters escaped, so a huge or
/// hostile field cannot flood or drive the terminal.
pub fn clip(s: &str) -> String {
    let n = s.chars().count();
    let shown: String = s.chars().take(CLIP).flat_map(char::escape_debug).collect();
    if n > CLIP {
        format!("{shown}... ({n} characters)")
    } else {
        shown
    }
}

/// `s` with its control characters escaped (`\u{1b}`, `\n`), so a title
/// or name from a file cannot drive the terminal; other characters,
/// quotes included, as they are.
pub fn printable(s: &str) -> String {
    s.chars()
        .flat_map(|c| {
            let escaped: Vec<char> = if c.is_control() {
                c.escape_default().collect()
            } else {
                vec![c]
            };
            escaped
        })
        .collect()
}

/// A path as a message shows it: whole up to [`PATH_CLIP`] characters,
/// else its start, its length and its file name, so that a path of any
/// length names the file without flooding the terminal.
pub fn shown_path(path: &Path) -> String {
    let text = path.display().to_string();
    let n = text.chars().count();
    if n <= PATH_CLIP {
        return text;
    }
    let start: String = text.chars().take(PATH_CLIP / 2).collect();
    let name = path
        .file_name()
        .map(|f| clip(&f.to_string_lossy()))
        .unwrap_or_default();
    format!("{start}... ({n} characters, file name {name})")
}

/// Characters of a path a message shows whole (see [`shown_path`]).
pub const PATH_CLIP: usize = 1024;

/// Characters of input text a message echoes (see [`clip`]).
pub const CLIP: usize = 80;
