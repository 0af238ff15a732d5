//! Self-contained HTML pages: the report of one gait ([`report`]) and the
//! interactive envelope ([`envelope`]). A page opens with no network: its
//! style, its scripts, its figures (inline SVG) and its data (JSON) are all
//! inside the one file.
//!
//! The 3-D fin is drawn with three.js, vendored unchanged from the npm
//! registry (`assets/three/`, its version and licence beside it). The
//! library ships as an ES module; a page inlines it as a classic script
//! whose trailing `export{local as Name,...}` clause becomes an object
//! `THREE` of the same names ([`three_script`]), so the page needs neither
//! a module loader nor a build step. The player that moves the fin
//! (`assets/report/fin3d.js`) evaluates the kinematics of Russo et al.
//! (2015) eqs. 4-7 in the page from the skeleton's segments and the gait
//! ([`fin3d`]), so that any gait of an envelope can be shown without
//! storing its motion; the browser test holds it to the library's own
//! positions and strains.

pub mod envelope;
pub mod fin3d;
pub mod report;

use crate::error::{Error, Result};
use std::fmt::Write as _;

/// three.js, as packed on the npm registry (version in `assets/three/VERSION`).
static THREE_MODULE: &str = include_str!("../../../assets/three/three.module.min.js");
/// The version of the vendored three.js.
pub const THREE_VERSION: &str = "0.170.0";
static STYLE: &str = include_str!("../../../assets/report/report.css");
static FIN3D: &str = include_str!("../../../assets/report/fin3d.js");

/// three.js as a classic script defining `THREE` (see the module doc).
pub fn three_script() -> Result<String> {
    let bad = || {
        Error::setting(
            "three.js",
            "the vendored module has no trailing export clause",
        )
    };
    let at = THREE_MODULE.rfind("export{").ok_or_else(bad)?;
    let clause = THREE_MODULE[at + "export{".len()..]
        .trim_end()
        .strip_suffix("};")
        .ok_or_else(bad)?;
    let mut names = String::new();
    for item in clause.split(',') {
        let (local, name) = item.split_once(" as ").unwrap_or((item, item));
        let _ = write!(names, "{}:{},", name.trim(), local.trim());
    }
    Ok(format!(
        "(function(){{\"use strict\";\n{}\nwindow.THREE=Object.freeze({{{names}}});}})();",
        &THREE_MODULE[..at]
    ))
}

/// `text` escaped for HTML text and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// `value` as JSON safe inside a `<script>` element (no `</` can close it).
pub fn script_json<T: serde::Serialize>(value: &T) -> Result<String> {
    let text = serde_json::to_string(value)
        .map_err(|e| Error::setting("report", format!("could not encode its data: {e}")))?;
    Ok(text.replace("</", "<\\/"))
}

/// An SVG figure's text ready to inline: its XML declaration dropped.
pub fn inline_svg(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(at) => &svg[at..],
        None => svg,
    }
}

/// A whole page: `title`, the `body` HTML, the page's `data` (JSON, as
/// `window.RAYGAIT`) and its own `script` after three.js and the player.
pub fn page(title: &str, body: &str, data: &str, script: &str) -> Result<String> {
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n{body}\n\
         <script id=\"raygait-data\" type=\"application/json\">{data}</script>\n\
         <script>\n{}\n</script>\n<script>\n{FIN3D}\n</script>\n<script>\n{script}\n</script>\n\
         </body>\n</html>\n",
        escape(title),
        three_script()?
    ))
}

/// A table: the header cells, then rows of cells (already escaped HTML).
pub fn table(id: &str, head: &[&str], rows: &[Vec<String>]) -> String {
    let mut out = format!("<table id=\"{id}\">\n<thead><tr>");
    for h in head {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in rows {
        out.push_str("<tr>");
        for c in row {
            let _ = write!(out, "<td>{c}</td>");
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

/// The 3-D view's markup: the canvas, play/pause, the cycle slider and the
/// colour choice (`share` and `probability` only with limits).
pub fn viewer(with_limits: bool) -> String {
    let mut options = String::from("<option value=\"strain\">strain</option>");
    if with_limits {
        options.push_str(
            "<option value=\"share\">strain / limit</option>\
             <option value=\"probability\">failure probability</option>",
        );
    }
    format!(
        "<div id=\"viewer\">\n<canvas id=\"fin3d\" width=\"900\" height=\"560\"></canvas>\n\
         <div class=\"controls\">\n<button id=\"play\" type=\"button\">pause</button>\n\
         <label>cycle <input id=\"cycle\" type=\"range\" min=\"0\" max=\"1000\" value=\"0\"></label>\n\
         <span id=\"cycle-text\">0.00</span>\n\
         <label>colour by <select id=\"color-by\">{options}</select></label>\n</div>\n\
         <div id=\"colorbar\"><span id=\"cb-lo\"></span><span id=\"cb-bar\"></span><span id=\"cb-hi\"></span> <span id=\"cb-name\"></span></div>\n\
         <p id=\"gait-text\" class=\"note\"></p>\n\
         <p class=\"note\">Drag to orbit, scroll to zoom. Each cell between two joint lines is coloured by the \
         cross-brace link at its outer edge; the radials are drawn dark.</p>\n</div>\n"
    )
}
