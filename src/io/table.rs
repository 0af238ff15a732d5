//! The one CSV table writer: every table raygait writes (joint tables,
//! tracks, tensile records, the reports of the analyses and studies) is
//! made by a [`Table`], on the csv crate.
//!
//! A table is
//! - its comment lines, each written as `# ` and the line (the provenance of
//!   a synthetic file, the command that remakes it);
//! - its column header;
//! - its rows of [`Cell`]s.
//!
//! Lines end in `\n`. A field is quoted only when it holds a comma, a quote
//! or a line break, and a quote inside it is doubled (the csv crate's
//! [`csv::QuoteStyle::Necessary`]). Each number is formatted as its cell
//! says, so every table keeps its own number formats.

use std::fmt::Write as _;

/// One field of a row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Cell<'a> {
    /// Text, as given.
    Text(&'a str),
    /// A number in Rust's shortest round-trip form (`{}`): read back, it is
    /// the same `f64`.
    Num(f64),
    /// A number to a fixed count of decimals (`{:.n}`).
    Fixed(f64, usize),
    /// A whole number.
    Int(u64),
    /// No value: the empty field.
    Empty,
}

impl<'a> From<&'a str> for Cell<'a> {
    fn from(s: &'a str) -> Self {
        Cell::Text(s)
    }
}

impl<'a> From<&'a String> for Cell<'a> {
    fn from(s: &'a String) -> Self {
        Cell::Text(s)
    }
}

impl From<bool> for Cell<'_> {
    fn from(b: bool) -> Self {
        Cell::Text(if b { "true" } else { "false" })
    }
}

impl From<f64> for Cell<'_> {
    fn from(v: f64) -> Self {
        Cell::Num(v)
    }
}

impl From<u64> for Cell<'_> {
    fn from(v: u64) -> Self {
        Cell::Int(v)
    }
}

impl From<usize> for Cell<'_> {
    fn from(v: usize) -> Self {
        Cell::Int(v as u64)
    }
}

impl From<u32> for Cell<'_> {
    fn from(v: u32) -> Self {
        Cell::Int(v.into())
    }
}

impl From<u8> for Cell<'_> {
    fn from(v: u8) -> Self {
        Cell::Int(v.into())
    }
}

impl<'a, T: Into<Cell<'a>>> From<Option<T>> for Cell<'a> {
    fn from(v: Option<T>) -> Self {
        v.map_or(Cell::Empty, Into::into)
    }
}

/// A CSV table being written into memory (see the module docs).
pub(crate) struct Table {
    csv: csv::Writer<Vec<u8>>,
    field: String,
}

impl Table {
    /// A table that starts with `comments`, one `# ` line each, then the
    /// column `header`.
    pub(crate) fn new<I>(comments: &[String], header: I) -> Table
    where
        I: IntoIterator,
        I::Item: AsRef<str>,
    {
        let mut lead = String::new();
        for c in comments {
            lead.push_str("# ");
            lead.push_str(c);
            lead.push('\n');
        }
        let mut table = Table {
            csv: csv::WriterBuilder::new()
                .flexible(true)
                .quote_style(csv::QuoteStyle::Necessary)
                .from_writer(lead.into_bytes()),
            field: String::new(),
        };
        for name in header {
            table.text(name.as_ref());
        }
        table.end_row();
        table
    }

    /// Writes one row.
    pub(crate) fn row(&mut self, cells: &[Cell<'_>]) {
        for &c in cells {
            self.cell(c);
        }
        self.end_row();
    }

    /// Writes a row of text fields (a header row after the first, as
    /// DeepLabCut's).
    pub(crate) fn text_row<I>(&mut self, fields: I)
    where
        I: IntoIterator,
        I::Item: AsRef<str>,
    {
        for f in fields {
            self.text(f.as_ref());
        }
        self.end_row();
    }

    /// The table's text.
    pub(crate) fn finish(self) -> String {
        let bytes = self
            .csv
            .into_inner()
            .expect("a table is written into memory, which cannot fail");
        String::from_utf8(bytes).expect("every field of a table is text")
    }

    fn cell(&mut self, c: Cell<'_>) {
        let field = &mut self.field;
        field.clear();
        let _ = match c {
            Cell::Text(s) => return put(&mut self.csv, s),
            Cell::Num(v) => write!(field, "{v}"),
            Cell::Fixed(v, decimals) => write!(field, "{v:.decimals$}"),
            Cell::Int(v) => write!(field, "{v}"),
            Cell::Empty => Ok(()),
        };
        put(&mut self.csv, field);
    }

    fn text(&mut self, s: &str) {
        put(&mut self.csv, s);
    }

    fn end_row(&mut self) {
        self.csv
            .write_record(None::<&[u8]>)
            .expect("a flexible table written into memory takes every row");
    }
}

fn put(csv: &mut csv::Writer<Vec<u8>>, field: &str) {
    csv.write_field(field)
        .expect("a flexible table written into memory takes every field");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_is_its_comment_lines_header_and_rows_byte_for_byte() {
        let comments = [
            "SYNTHETIC: made by a test".to_string(),
            String::new(),
            "planform = \"rhomboid\", span 279".to_string(),
        ];
        let mut table = Table::new(&comments, ["name", "note", "x", "n"]);
        table.row(&["plain".into(), "a, b".into(), 0.1.into(), 7usize.into()]);
        table.row(&[
            "say \"hi\"".into(),
            "line\nbreak".into(),
            Cell::Fixed(2.0 / 3.0, 4),
            Cell::Empty,
        ]);
        table.row(&[
            "cr\r".into(),
            "\"".into(),
            Cell::Num(1e-7),
            Some(3u32).into(),
        ]);
        table.row(&[
            true.into(),
            None::<f64>.into(),
            Cell::Num(-0.0),
            u64::MAX.into(),
        ]);
        table.text_row(["x", "y", "likelihood", ""]);
        assert_eq!(
            table.finish(),
            "# SYNTHETIC: made by a test\n\
             # \n\
             # planform = \"rhomboid\", span 279\n\
             name,note,x,n\n\
             plain,\"a, b\",0.1,7\n\
             \"say \"\"hi\"\"\",\"line\nbreak\",0.6667,\n\
             \"cr\r\",\"\"\"\",0.0000001,3\n\
             true,,-0,18446744073709551615\n\
             x,y,likelihood,\n"
        );
    }

    #[test]
    fn a_table_without_comments_starts_with_its_header() {
        let mut table = Table::new(&[], ["a", "b"]);
        table.row(&[Cell::Fixed(1.25, 1), Cell::Fixed(-3.0, 3)]);
        assert_eq!(table.finish(), "a,b\n1.2,-3.000\n");
    }

    #[test]
    fn the_csv_reader_reads_back_what_a_table_wrote() {
        let texts = [
            "plain",
            "a, b",
            "say \"hi\"",
            "line\nbreak",
            "cr\r\nlf",
            "a # inside",
            "",
        ];
        let numbers = [0.1, 2.0 / 3.0, -1e-300, 123_456_789.012_345_67, f64::MAX];
        let comments = ["provenance, with a comma".to_string()];
        let mut table = Table::new(&comments, ["text", "number"]);
        for (t, &v) in texts.iter().zip(numbers.iter().cycle()) {
            table.row(&[(*t).into(), v.into()]);
        }
        let text = table.finish();
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let header: Vec<String> = reader
            .headers()
            .expect("a header")
            .iter()
            .map(String::from)
            .collect();
        assert_eq!(header, ["text", "number"]);
        let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("a row")).collect();
        assert_eq!(rows.len(), texts.len());
        for ((row, t), &v) in rows.iter().zip(texts).zip(numbers.iter().cycle()) {
            assert_eq!(&row[0], t);
            let back: f64 = row[1].parse().expect("a number");
            assert_eq!(back.to_bits(), v.to_bits(), "{v} read back as {back}");
        }
    }
}
