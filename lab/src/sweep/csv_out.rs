//! CSV text written with the `csv` crate (quoting of commas, quotes and newlines in names).

/// A CSV table built in memory: a header, then rows of the same length.
pub(crate) struct CsvTable {
    width: usize,
    w: csv::Writer<Vec<u8>>,
}

impl CsvTable {
    /// A table with this header and no row.
    pub fn new<S: AsRef<str>>(header: impl IntoIterator<Item = S>) -> Self {
        let header: Vec<String> = header.into_iter().map(|s| s.as_ref().to_string()).collect();
        let mut t = Self {
            width: header.len(),
            w: csv::WriterBuilder::new()
                .terminator(csv::Terminator::Any(b'\n'))
                .from_writer(Vec::new()),
        };
        t.row(header);
        t
    }

    /// Appends one row; it must have the header's number of fields.
    pub fn row<S: AsRef<[u8]>>(&mut self, fields: impl IntoIterator<Item = S>) {
        let fields: Vec<S> = fields.into_iter().collect();
        assert_eq!(fields.len(), self.width, "a CSV row of the wrong width");
        // Writing into a Vec has no I/O error; equal widths rule out the only other one.
        self.w
            .write_record(fields)
            .expect("writing CSV into memory cannot fail");
    }

    /// The table's text, header first, each line ended by a newline.
    pub fn finish(self) -> String {
        let bytes = self
            .w
            .into_inner()
            .map_err(|e| e.into_error())
            .expect("flushing CSV into memory cannot fail");
        String::from_utf8(bytes).expect("CSV fields are strings")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_with_commas_quotes_and_newlines_are_quoted() {
        let mut t = CsvTable::new(["a", "b"]);
        t.row(["x,y", "say \"hi\""]);
        t.row(["two\nlines", ""]);
        assert_eq!(
            t.finish(),
            "a,b\n\"x,y\",\"say \"\"hi\"\"\"\n\"two\nlines\",\n"
        );
    }
}
