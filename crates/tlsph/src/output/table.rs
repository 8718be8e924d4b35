//! A table of named columns: the rows of a run's CSV files (`final.csv`, `faces.csv`,
//! `cracks.csv`, the histories) held in memory, and their text. The files are written from
//! the table, and a caller that keeps a run in memory (the Python module) reads the same
//! values from it.

use std::fmt::Write as _;
use std::io::Write;

/// One column of a [`Table`].
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Whole numbers (an index, a 0/1 flag), written as they are.
    Integer(Vec<i64>),
    /// Real numbers, written as the shortest text that reads back as the same number
    /// (`{:e}`: `1.25e-6`).
    Real(Vec<f64>),
    /// Names (the body of a particle), written as they are.
    Text(Vec<String>),
}

impl Column {
    /// The number of rows.
    pub fn len(&self) -> usize {
        match self {
            Column::Integer(v) => v.len(),
            Column::Real(v) => v.len(),
            Column::Text(v) => v.len(),
        }
    }

    /// Whether the column has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes row `row` of the column.
    fn write(&self, row: usize, out: &mut String) {
        // Writing into a `String` cannot fail.
        match self {
            Column::Integer(v) => {
                let _ = write!(out, "{}", v[row]);
            }
            Column::Real(v) => {
                let _ = write!(out, "{:e}", v[row]);
            }
            Column::Text(v) => out.push_str(&v[row]),
        }
    }
}

/// Named columns of equal length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// The column names, in order.
    pub header: Vec<String>,
    /// The columns, one per name.
    pub columns: Vec<Column>,
}

impl Table {
    /// A table of real columns named `header`, with no rows yet ([`Table::push_reals`]).
    pub fn of_reals(header: &[String]) -> Self {
        Table {
            header: header.to_vec(),
            columns: header.iter().map(|_| Column::Real(Vec::new())).collect(),
        }
    }

    /// The table of real columns named `header` with the rows `rows`.
    pub fn from_rows(header: Vec<String>, rows: &[Vec<f64>]) -> Self {
        let columns = (0..header.len())
            .map(|k| Column::Real(rows.iter().map(|r| r[k]).collect()))
            .collect();
        Table { header, columns }
    }

    /// Appends a row to a table of real columns; a value beyond the last column, or a column
    /// that is not real, is left out.
    pub fn push_reals(&mut self, row: &[f64]) {
        for (column, &v) in self.columns.iter_mut().zip(row) {
            if let Column::Real(values) = column {
                values.push(v);
            }
        }
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Column::len)
    }

    /// The real column named `name`.
    pub fn reals(&self, name: &str) -> Option<&[f64]> {
        let k = self.header.iter().position(|h| h == name)?;
        match &self.columns[k] {
            Column::Real(v) => Some(v),
            _ => None,
        }
    }

    /// The header line of the CSV text: the names joined by commas, and a newline.
    pub fn header_line(&self) -> String {
        let mut line = self.header.join(",");
        line.push('\n');
        line
    }

    /// Writes the rows of the CSV text, one line each ([`Column`] says how each value is
    /// written), through one line buffer.
    pub fn write_rows(&self, out: &mut dyn Write) -> std::io::Result<()> {
        let mut line = String::new();
        for row in 0..self.rows() {
            line.clear();
            for (k, column) in self.columns.iter().enumerate() {
                if k > 0 {
                    line.push(',');
                }
                column.write(row, &mut line);
            }
            line.push('\n');
            out.write_all(line.as_bytes())?;
        }
        Ok(())
    }

    /// The rows of the CSV text ([`Table::write_rows`]).
    pub fn rows_text(&self) -> Vec<u8> {
        let mut out = Vec::new();
        // Writing into a `Vec` cannot fail.
        let _ = self.write_rows(&mut out);
        out
    }

    /// The CSV text: the header line and the rows.
    pub fn csv(&self) -> Vec<u8> {
        let mut text = self.header_line().into_bytes();
        text.extend(self.rows_text());
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_column_is_written_in_its_own_way() {
        let t = Table {
            header: ["id", "body", "x", "cut"].map(String::from).to_vec(),
            columns: vec![
                Column::Integer(vec![0, 17]),
                Column::Text(vec!["flyer".into(), "target".into()]),
                Column::Real(vec![-2.5e-3, 1.0 / 3.0]),
                Column::Integer(vec![1, 0]),
            ],
        };
        assert_eq!(
            String::from_utf8(t.csv()).unwrap(),
            "id,body,x,cut\n0,flyer,-2.5e-3,1\n17,target,3.333333333333333e-1,0\n"
        );
        let mut h = Table::of_reals(&["time", "a"].map(String::from));
        h.push_reals(&[1e-9, f64::NAN]);
        h.push_reals(&[2e-9, -4.0]);
        assert_eq!(h.rows(), 2);
        assert_eq!(h.reals("time"), Some(&[1e-9, 2e-9][..]));
        assert_eq!(
            String::from_utf8(h.csv()).unwrap(),
            "time,a\n1e-9,NaN\n2e-9,-4e0\n"
        );
    }
}
