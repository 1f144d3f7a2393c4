//! The report document: sections of text, commands, tables and figures, written as one
//! self-contained `index.html` (PNGs embedded as base64 data URIs, SVGs linked beside it) and
//! its Markdown twin `index.md` (figures linked by relative path).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::ReportError;
use crate::figure::{FigureFiles, write_atomic};

/// A table in the SPEC §4 form (`Model | RMSE | MAE | R²`, …).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Caption, e.g. "KS criterion · interpolation · regression (test set)".
    pub caption: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells, already formatted.
    pub rows: Vec<Vec<String>>,
    /// The best model with the reason (shown under the table). Empty: none.
    pub best: String,
}

/// A figure of the report.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureEntry {
    /// One-sentence caption.
    pub caption: String,
    /// The saved PNG and SVG.
    pub files: FigureFiles,
}

/// One section: heading, paragraphs, shell commands, tables, figures (in that order).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Section {
    /// Heading.
    pub heading: String,
    /// Plain-text paragraphs.
    pub paragraphs: Vec<String>,
    /// Links (text, relative address), one paragraph each, after the paragraphs.
    pub links: Vec<(String, String)>,
    /// Shell commands, shown as one code block (how to reproduce).
    pub commands: Vec<String>,
    /// Tables.
    pub tables: Vec<Table>,
    /// Figures.
    pub figures: Vec<FigureEntry>,
}

/// The whole report.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Document {
    /// Title.
    pub title: String,
    /// Sections in order.
    pub sections: Vec<Section>,
}

/// The two files of a written report.
#[derive(Clone, Debug, PartialEq)]
pub struct DocumentFiles {
    /// `index.html`, self-contained.
    pub html: PathBuf,
    /// `index.md`, linking the figures beside it.
    pub markdown: PathBuf,
}

impl Document {
    /// Every figure of the document, in order.
    pub fn figures(&self) -> impl Iterator<Item = &FigureEntry> {
        self.sections.iter().flat_map(|s| s.figures.iter())
    }

    /// Writes `dir/index.html` and `dir/index.md` (atomically). Figure paths are written
    /// relative to `dir` when they lie inside it.
    pub fn write(&self, dir: &Path) -> Result<DocumentFiles, ReportError> {
        let html = dir.join("index.html");
        let markdown = dir.join("index.md");
        write_atomic(&html, self.to_html(dir)?.as_bytes())?;
        write_atomic(&markdown, self.to_markdown(dir).as_bytes())?;
        Ok(DocumentFiles { html, markdown })
    }

    /// The Markdown text; figure links relative to `dir`.
    pub fn to_markdown(&self, dir: &Path) -> String {
        let mut md = format!("# {}\n\n", self.title);
        for s in &self.sections {
            let _ = writeln!(md, "## {}\n", s.heading);
            for p in &s.paragraphs {
                let _ = writeln!(md, "{p}\n");
            }
            for (text, href) in &s.links {
                let _ = writeln!(md, "[{text}]({href})\n");
            }
            if !s.commands.is_empty() {
                let _ = writeln!(md, "```sh\n{}\n```\n", s.commands.join("\n"));
            }
            for t in &s.tables {
                let _ = writeln!(md, "**{}**\n", t.caption);
                let _ = writeln!(md, "| {} |", t.header.join(" | "));
                let _ = writeln!(md, "|{}|", vec![" --- "; t.header.len()].join("|"));
                for r in &t.rows {
                    let _ = writeln!(
                        md,
                        "| {} |",
                        r.iter()
                            .map(|c| c.replace('|', "\\|"))
                            .collect::<Vec<_>>()
                            .join(" | ")
                    );
                }
                md.push('\n');
                if !t.best.is_empty() {
                    let _ = writeln!(md, "Best: {}\n", t.best);
                }
            }
            for f in &s.figures {
                let png = relative(dir, &f.files.png);
                let svg = relative(dir, &f.files.svg);
                let _ = writeln!(
                    md,
                    "![{}]({png})\n\n*{}* ([SVG]({svg}))\n",
                    f.caption, f.caption
                );
            }
        }
        md
    }

    /// The HTML text: PNGs embedded, SVGs linked relative to `dir`.
    pub fn to_html(&self, dir: &Path) -> Result<String, ReportError> {
        let mut h = String::new();
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
            escape(&self.title),
            STYLE,
            escape(&self.title)
        );
        for s in &self.sections {
            let _ = writeln!(h, "<h2>{}</h2>", escape(&s.heading));
            for p in &s.paragraphs {
                let _ = writeln!(h, "<p>{}</p>", escape(p));
            }
            for (text, href) in &s.links {
                let _ = writeln!(
                    h,
                    "<p><a href=\"{}\">{}</a></p>",
                    escape(href),
                    escape(text)
                );
            }
            if !s.commands.is_empty() {
                let _ = writeln!(
                    h,
                    "<pre><code>{}</code></pre>",
                    escape(&s.commands.join("\n"))
                );
            }
            for t in &s.tables {
                let _ = writeln!(h, "<table>\n<caption>{}</caption>", escape(&t.caption));
                let _ = writeln!(
                    h,
                    "<tr>{}</tr>",
                    t.header
                        .iter()
                        .map(|c| format!("<th>{}</th>", escape(c)))
                        .collect::<String>()
                );
                for r in &t.rows {
                    let _ = writeln!(
                        h,
                        "<tr>{}</tr>",
                        r.iter()
                            .map(|c| format!("<td>{}</td>", escape(c)))
                            .collect::<String>()
                    );
                }
                h.push_str("</table>\n");
                if !t.best.is_empty() {
                    let _ = writeln!(h, "<p class=\"best\">Best: {}</p>", escape(&t.best));
                }
            }
            for f in &s.figures {
                let bytes =
                    std::fs::read(&f.files.png).map_err(|e| ReportError::io(&f.files.png, e))?;
                let _ = writeln!(
                    h,
                    "<figure>\n<img alt=\"{}\" src=\"data:image/png;base64,{}\">\n<figcaption>{} (<a href=\"{}\">PNG</a>, <a href=\"{}\">SVG</a>)</figcaption>\n</figure>",
                    escape(&f.caption),
                    base64(&bytes),
                    escape(&f.caption),
                    escape(&relative(dir, &f.files.png)),
                    escape(&relative(dir, &f.files.svg)),
                );
            }
        }
        h.push_str("</body>\n</html>\n");
        Ok(h)
    }
}

/// Minimal print-friendly style.
const STYLE: &str = "body{font-family:'DejaVu Sans',sans-serif;max-width:1700px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #bbb;padding:3px 8px;text-align:right}\
th:first-child,td:first-child{text-align:left}caption{font-weight:bold;text-align:left;padding:4px 0}\
img{max-width:100%;border:1px solid #ddd}pre{background:#f4f4f4;padding:8px;overflow-x:auto}.best{font-style:italic}";

/// `path` relative to `dir` (with `/` separators) when inside it, else as given.
fn relative(dir: &Path, path: &Path) -> String {
    let rel = path.strip_prefix(dir).unwrap_or(path);
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// HTML-escapes text (`& < > "`).
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Standard base64 (RFC 4648 §4, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_rfc_4648_test_vectors() {
        // RFC 4648 §10.
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded);
        }
    }

    #[test]
    fn html_escapes_markup_in_text() {
        assert_eq!(escape("a < b & \"c\""), "a &lt; b &amp; &quot;c&quot;");
    }
}
