//! The one reader of the numeric CSV tables input files point at (airfoil tables, gridded
//! airwakes, ship-motion records): blank lines and `#` comment lines are skipped, the first
//! other line is a header of column names, every later line a row of finite numbers, one per
//! header column. What the columns mean is the caller's; errors name the file and line.

use crate::error::{Error, Result};
use std::path::Path;

/// A numeric table as written: the header's names and the rows, each with its 1-based line.
#[derive(Clone, Debug, PartialEq)]
pub struct NumericCsv {
    pub header_line: usize,
    pub columns: Vec<String>,
    pub rows: Vec<CsvRow>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct CsvRow {
    pub line: usize,
    pub values: Vec<f64>,
}

/// An input error at `line` of `path`.
pub fn line_error(path: &Path, line: usize, message: impl std::fmt::Display) -> Error {
    Error::Input {
        file: path.to_path_buf(),
        line: Some(line),
        key: String::new(),
        message: message.to_string(),
    }
}

/// Reads the file at `path`; `what` names the table in messages ("airfoil table").
pub fn read(path: &Path, what: &str) -> Result<NumericCsv> {
    parse(path, &super::source::read_input(path, what)?, what)
}

/// [`read`] on text already in memory (`path` names it in errors).
pub fn parse(path: &Path, text: &str, what: &str) -> Result<NumericCsv> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (header_line, header) = lines
        .next()
        .ok_or_else(|| line_error(path, 1, format!("empty {what} (no header line)")))?;
    let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let rows = lines
        .map(|(line, text)| {
            let cells: Vec<&str> = text.split(',').map(str::trim).collect();
            if cells.len() != columns.len() {
                return Err(line_error(
                    path,
                    line,
                    format!(
                        "expected {} comma-separated values (one per header column), found {}",
                        columns.len(),
                        cells.len()
                    ),
                ));
            }
            let values = cells
                .iter()
                .zip(&columns)
                .map(|(cell, name)| {
                    cell.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| {
                            line_error(
                                path,
                                line,
                                format!("`{name}` must be a finite number (got `{cell}`)"),
                            )
                        })
                })
                .collect::<Result<Vec<f64>>>()?;
            Ok(CsvRow { line, values })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(NumericCsv {
        header_line,
        columns,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(e: Error) -> (Option<usize>, String) {
        match e {
            Error::Input { line, message, .. } => (line, message),
            other => panic!("{other}"),
        }
    }

    #[test]
    fn comments_are_skipped_and_rows_keep_their_lines() {
        let t = parse(
            Path::new("t.csv"),
            "# note\n\na, b\n1, 2\n# mid\n3,4e-1\n",
            "t",
        )
        .unwrap();
        assert_eq!(t.header_line, 3);
        assert_eq!(t.columns, ["a", "b"]);
        assert_eq!(t.rows[1].line, 6);
        assert_eq!(t.rows[1].values, [3.0, 0.4]);
    }

    #[test]
    fn ragged_rows_and_bad_numbers_name_their_line_and_column() {
        let p = Path::new("t.csv");
        let (line, m) = message(parse(p, "a,b\n1,2\n3\n", "t").unwrap_err());
        assert_eq!(line, Some(3));
        assert!(m.contains("expected 2") && m.contains("found 1"), "{m}");
        let (line, m) = message(parse(p, "a,b\n1,NaN\n", "t").unwrap_err());
        assert_eq!(line, Some(2));
        assert!(m.contains("`b` must be a finite number (got `NaN`)"), "{m}");
        let (_, m) = message(parse(p, "# only\n", "airfoil table").unwrap_err());
        assert!(m.contains("empty airfoil table"), "{m}");
    }
}
