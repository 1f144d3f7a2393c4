//! The one reader of a dataset CSV (`granclust sweep collect`'s file, SPEC §3 columns, or the
//! synthetic reference sets): the header and the rows, cells trimmed, columns found by name so
//! that a file with more columns than a reader needs (a newer collect) reads unchanged. The
//! study's table, the report's maps, the explore oracle and `sweep compare` all read through it
//! and keep only what they check.

use std::path::{Path, PathBuf};

/// A dataset CSV held in memory: its header and its rows.
#[derive(Clone, Debug)]
pub struct DatasetCsv {
    path: PathBuf,
    header: csv::StringRecord,
    rows: Vec<csv::StringRecord>,
}

/// Why a dataset CSV could not be read: the file, and what the CSV reader or the file system
/// said (with the row where there is one).
#[derive(Debug)]
pub struct CsvError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong.
    pub message: String,
    /// The I/O error, when the file could not be read.
    pub io: Option<std::io::Error>,
}

impl std::fmt::Display for CsvError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.message)
    }
}

impl std::error::Error for CsvError {}

/// One data row (1-based `row`, and the file `line` it starts on).
#[derive(Clone, Copy, Debug)]
pub struct Row<'a> {
    /// 1-based data row.
    pub row: usize,
    /// 1-based line of the file.
    pub line: usize,
    record: &'a csv::StringRecord,
}

impl<'a> Row<'a> {
    /// The text of column `c` ("" where the row is short).
    pub fn text(&self, c: usize) -> &'a str {
        self.record.get(c).unwrap_or("")
    }

    /// The number in column `c`, `None` where it is empty or not a number.
    pub fn number(&self, c: usize) -> Option<f64> {
        self.text(c).parse().ok()
    }

    /// The row as a serde type, its fields matched to the header by name.
    pub fn deserialize<T: serde::de::DeserializeOwned>(
        &self,
        header: &csv::StringRecord,
    ) -> Result<T, csv::Error> {
        self.record.deserialize(Some(header))
    }
}

impl DatasetCsv {
    /// Reads the file at `path`.
    pub fn read(path: &Path) -> Result<Self, CsvError> {
        let bytes = std::fs::read(path).map_err(|e| CsvError {
            path: path.to_path_buf(),
            message: e.to_string(),
            io: Some(e),
        })?;
        Self::from_bytes(path, &bytes)
    }

    /// Parses CSV bytes; `path` names the source in errors.
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self, CsvError> {
        let err = |e: csv::Error| CsvError {
            path: path.to_path_buf(),
            message: e.to_string(),
            io: None,
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(bytes);
        let header = reader.headers().map_err(err)?.clone();
        let rows = reader
            .records()
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        Ok(Self {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    /// The file it was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The column names.
    pub fn header(&self) -> &csv::StringRecord {
        &self.header
    }

    /// The column names, as strings.
    pub fn columns(&self) -> Vec<String> {
        self.header.iter().map(str::to_string).collect()
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The data rows, in file order.
    pub fn rows(&self) -> impl Iterator<Item = Row<'_>> {
        self.rows.iter().enumerate().map(|(i, record)| Row {
            row: i + 1,
            line: record.position().map_or(i + 2, |p| p.line() as usize),
            record,
        })
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True without data rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Every row as a serde type (columns by name, extra columns ignored); an error names the
    /// file and the row.
    pub fn deserialize<T: serde::de::DeserializeOwned>(&self) -> Result<Vec<T>, CsvError> {
        self.rows()
            .map(|r| {
                r.deserialize(&self.header).map_err(|e| CsvError {
                    path: self.path.clone(),
                    message: format!("row {}: {e}", r.row),
                    io: None,
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Deserialize)]
    struct Point {
        n_particles: f64,
        amplitude_mm: f64,
        delta_min: Option<f64>,
    }

    #[test]
    fn columns_by_name_extra_columns_and_empty_cells() {
        let text =
            "n_particles, amplitude_mm,new_column,delta_min\n1834, 2.0,x,\n2214,3.5,y,0.25\n";
        let csv = DatasetCsv::from_bytes(Path::new("d.csv"), text.as_bytes()).unwrap();
        assert_eq!(csv.column("amplitude_mm"), Some(1));
        let rows: Vec<Row> = csv.rows().collect();
        assert_eq!((rows[1].row, rows[1].line), (2, 3));
        assert_eq!(rows[0].number(3), None);
        assert_eq!(rows[1].number(1), Some(3.5));
        let points: Vec<Point> = csv.deserialize().unwrap();
        assert_eq!(points[0].delta_min, None);
        assert_eq!(points[1].delta_min, Some(0.25));
        assert_eq!(
            (points[1].n_particles, points[1].amplitude_mm),
            (2214.0, 3.5)
        );
        let e = DatasetCsv::read(Path::new("/nonexistent/d.csv")).unwrap_err();
        assert!(e.to_string().starts_with("/nonexistent/d.csv: "), "{e}");
    }
}
