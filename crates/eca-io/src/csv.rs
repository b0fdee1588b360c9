//! CSV tables with the toolkit's fixed number format ([`CsvOut`]), written
//! the same way by the CLI, the explorer's export and the rays files.
//!
//! ## Number format
//!
//! * Floats: the shortest decimal that round-trips to the same `f64`
//!   (the `zmij` crate, Schubfach-based like ryu and faster), e.g. `0.135`, `100.0`, `-12.925553`, `1.5e-7`.
//! * Zero is `0.0` (a negative zero too).
//! * Infinities: `inf` and `-inf`.
//! * Undefined values: an empty cell.
//! * `NaN` is never written: a NaN reaching the writer is a bug and ends
//!   the command with an internal error naming the cell.
//! * Integers (indices, counts): plain decimal.
//!
//! Rows are streamed: each row goes to the writer as soon as it is computed,
//! through the writer's own buffer (64 KiB), without any per-row
//! allocation.

use std::io::Write;

/// One number in the table format, as a string: the shortest round trip
/// (`0.135`, `1.5e-7`), `0.0` for either zero, `inf`/`-inf`; `None` for NaN
/// (which a table never holds: [`CsvOut`] refuses it).
///
/// ```
/// use eca_io::csv::format_f64;
/// assert_eq!(format_f64(0.135).as_deref(), Some("0.135"));
/// assert_eq!(format_f64(-0.0).as_deref(), Some("0.0"));
/// assert_eq!(format_f64(f64::NEG_INFINITY).as_deref(), Some("-inf"));
/// assert_eq!(format_f64(f64::NAN), None);
/// ```
pub fn format_f64(v: f64) -> Option<String> {
    if v.is_nan() {
        None
    } else if v == f64::INFINITY {
        Some("inf".into())
    } else if v == f64::NEG_INFINITY {
        Some("-inf".into())
    } else {
        let v = if v == 0.0 { 0.0 } else { v };
        Some(zmij::Buffer::new().format_finite(v).to_owned())
    }
}

use eca_core::ExtReal;

use crate::error::{Error, Result};

/// A CSV table writer with the fixed number format of this module.
///
/// Write the header with [`CsvOut::header`], then for each row one call per
/// cell and [`CsvOut::end_row`]; [`CsvOut::finish`] flushes.
///
/// Text cells go through the csv crate's quoting (`csv_core`, the engine of
/// the `csv` crate, with its `Necessary` quote style: a cell is quoted when
/// it holds a comma, a quote or a line break, and a record of one empty cell
/// is written as `""`). Numeric cells (floats, `inf`, integers) can never
/// need quoting, so they are appended to the output buffer directly: the
/// per-byte quoting scan of every numeric cell was a fifth of the run time
/// of a large sweep (docs/benchmarks.md, "CLI sweep").
pub struct CsvOut<'w> {
    out: Box<dyn Write + 'w>,
    buf: Vec<u8>,
    quoting: csv_core::Writer,
    floats: zmij::Buffer,
    ints: itoa::Buffer,
    names: Vec<String>,
    field: usize,
    /// Bytes of the current record so far (to write `""` for a record that
    /// is one empty cell, as the csv crate does).
    record_start: usize,
    row: u64,
    /// The buffer is written out once it holds this much ([`BUFFER`];
    /// never, for a fragment kept in memory).
    limit: usize,
    /// Per column, the last float written and its text: many columns hold
    /// one value for many rows (a plane's z, the depth of field), and
    /// formatting is most of the cost of a table.
    cache: Vec<Formatted>,
}

#[derive(Clone, Copy)]
struct Formatted {
    bits: u64,
    len: u8,
    text: [u8; 24],
}

impl Formatted {
    const EMPTY: Formatted = Formatted {
        bits: 0,
        len: 0,
        text: [0; 24],
    };
}

/// Size of the output buffer: it is written out once it holds this much.
const BUFFER: usize = 1 << 16;

impl<'w> CsvOut<'w> {
    /// A table writer on `out`.
    pub fn new(out: Box<dyn Write + 'w>) -> CsvOut<'w> {
        CsvOut::with_buffer(out, Vec::with_capacity(BUFFER + 1024))
    }

    /// A table writer on `out` formatting into `buf`.
    fn with_buffer(out: Box<dyn Write + 'w>, buf: Vec<u8>) -> CsvOut<'w> {
        CsvOut {
            out,
            buf,
            quoting: csv_core::WriterBuilder::new()
                .quote_style(csv_core::QuoteStyle::Necessary)
                .build(),
            floats: zmij::Buffer::new(),
            ints: itoa::Buffer::new(),
            names: Vec::new(),
            field: 0,
            record_start: 0,
            row: 0,
            limit: BUFFER,
            cache: Vec::new(),
        }
    }

    /// A fragment of a table formatted in memory ([`CsvOut::fragment`]
    /// without a writer): the rows stay in its buffer, which starts with
    /// `capacity` bytes, until [`CsvOut::into_rows`] hands them over, so
    /// they are not copied from one buffer to another.
    ///
    /// ```
    /// use eca_io::csv::CsvOut;
    /// let names = ["z".to_string(), "n".to_string()];
    /// let mut frag = CsvOut::memory_fragment(&names, 0, 64);
    /// frag.f64(0.5)?;
    /// frag.u64(3)?;
    /// frag.end_row()?;
    /// let mut text = Vec::new();
    /// let mut table = CsvOut::new(Box::new(&mut text));
    /// table.header(&names)?;
    /// table.append_rows(&frag.into_rows(), 1)?;
    /// table.finish()?;
    /// assert_eq!(text, b"z,n\n0.5,3\n");
    /// # Ok::<(), eca_io::error::Error>(())
    /// ```
    pub fn memory_fragment(names: &[String], first_row: u64, capacity: usize) -> CsvOut<'static> {
        let mut o = CsvOut::with_buffer(Box::new(std::io::sink()), Vec::with_capacity(capacity));
        o.names = names.to_vec();
        o.row = first_row;
        o.limit = usize::MAX;
        o
    }

    /// The rows of a [`CsvOut::memory_fragment`] (of any writer: what its
    /// buffer holds and has not written out).
    pub fn into_rows(self) -> Vec<u8> {
        self.buf
    }

    /// A writer of a fragment of a table: rows only, no header, the column
    /// `names` and the number of the fragment's first data row (0-based)
    /// given so that a bad cell is named as in the whole table. Append the
    /// finished fragment to the table with [`CsvOut::append_rows`].
    pub fn fragment(out: Box<dyn Write + 'w>, names: &[String], first_row: u64) -> CsvOut<'w> {
        let mut o = CsvOut::new(out);
        o.names = names.to_vec();
        o.row = first_row;
        o
    }

    /// The column names given to [`CsvOut::header`].
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Appends `rows` complete rows already formatted by a
    /// [`CsvOut::fragment`] writer.
    pub fn append_rows(&mut self, bytes: &[u8], rows: u64) -> Result<()> {
        debug_assert_eq!(self.field, 0, "append_rows in the middle of a row");
        self.row += rows;
        if bytes.len() >= BUFFER {
            // A large fragment goes straight to the writer, not through the
            // buffer (one copy of the bytes fewer).
            self.flush_buffer()?;
            self.out
                .write_all(bytes)
                .map_err(|e| Error::io("writing the output", &e))?;
        } else {
            self.buf.extend_from_slice(bytes);
            if self.buf.len() >= BUFFER {
                self.flush_buffer()?;
            }
        }
        self.record_start = self.buf.len();
        Ok(())
    }

    /// Writes the header row; the names are kept to name a bad cell.
    pub fn header<S: AsRef<str>>(&mut self, names: &[S]) -> Result<()> {
        self.names = names.iter().map(|s| s.as_ref().to_owned()).collect();
        for n in names {
            self.text(n.as_ref().as_bytes());
        }
        self.end_line()
    }

    /// Starts a cell: the delimiter before every cell but the first.
    #[inline]
    fn sep(&mut self) {
        if self.field > 0 {
            self.buf.push(b',');
        }
        self.field += 1;
    }

    /// A cell that never needs quoting (a number or `inf`).
    #[inline]
    fn raw(&mut self, bytes: &[u8]) {
        self.sep();
        self.buf.extend_from_slice(bytes);
    }

    /// A text cell, quoted when needed.
    fn text(&mut self, bytes: &[u8]) {
        self.sep();
        if self.quoting.should_quote(bytes) {
            // At most 2 + 2·len bytes: every byte a doubled quote.
            let at = self.buf.len();
            self.buf.resize(at + 2 + 2 * bytes.len(), 0);
            self.buf[at] = b'"';
            let (_, _, n) = csv_core::quote(bytes, &mut self.buf[at + 1..], b'"', b'\\', true);
            self.buf[at + 1 + n] = b'"';
            self.buf.truncate(at + 2 + n);
        } else {
            self.buf.extend_from_slice(bytes);
        }
    }

    /// A float cell: shortest round-trip, `inf`/`-inf`; NaN is an internal
    /// error.
    #[inline]
    pub fn f64(&mut self, v: f64) -> Result<()> {
        if v.is_finite() {
            // Signed zero prints as 0.0: the sign of a zero is an artefact
            // of rounding, not information.
            let v = if v == 0.0 { 0.0 } else { v };
            let bits = v.to_bits();
            let slot = self.field;
            if self.cache.len() <= slot {
                self.cache.resize(slot + 1, Formatted::EMPTY);
            }
            let c = &mut self.cache[slot];
            if c.len == 0 || c.bits != bits {
                let s = self.floats.format_finite(v).as_bytes();
                // A shortest f64 is at most 24 bytes.
                let n = s.len().min(c.text.len());
                c.text[..n].copy_from_slice(&s[..n]);
                c.len = n as u8;
                c.bits = bits;
            }
            if self.field > 0 {
                self.buf.push(b',');
            }
            self.field += 1;
            // The whole 24-byte text, then the length: a copy of a fixed
            // size is a few vector moves, one of a variable size a call.
            let at = self.buf.len();
            self.buf.extend_from_slice(&c.text);
            self.buf.truncate(at + c.len as usize);
            Ok(())
        } else if v.is_nan() {
            Err(self.nan())
        } else if v > 0.0 {
            self.raw(b"inf");
            Ok(())
        } else {
            self.raw(b"-inf");
            Ok(())
        }
    }

    /// An optional float: empty cell for `None` (undefined).
    #[inline]
    pub fn opt_f64(&mut self, v: Option<f64>) -> Result<()> {
        match v {
            Some(v) => self.f64(v),
            None => self.empty(),
        }
    }

    /// An extended real: `inf`, `-inf` or the finite value.
    #[inline]
    pub fn ext(&mut self, v: ExtReal) -> Result<()> {
        match v {
            ExtReal::Finite(x) => self.f64(x),
            ExtReal::PosInfinity => {
                self.raw(b"inf");
                Ok(())
            }
            ExtReal::NegInfinity => {
                self.raw(b"-inf");
                Ok(())
            }
        }
    }

    /// An unsigned integer cell.
    #[inline]
    pub fn u64(&mut self, v: u64) -> Result<()> {
        self.sep();
        self.buf.extend_from_slice(self.ints.format(v).as_bytes());
        Ok(())
    }

    /// A signed integer cell.
    #[inline]
    pub fn i64(&mut self, v: i64) -> Result<()> {
        self.sep();
        self.buf.extend_from_slice(self.ints.format(v).as_bytes());
        Ok(())
    }

    /// A text cell (quoted when needed).
    #[inline]
    pub fn str(&mut self, s: &str) -> Result<()> {
        self.text(s.as_bytes());
        Ok(())
    }

    /// An empty cell (undefined value).
    #[inline]
    pub fn empty(&mut self) -> Result<()> {
        self.sep();
        Ok(())
    }

    /// Ends the current row.
    #[inline]
    pub fn end_row(&mut self) -> Result<()> {
        self.row += 1;
        self.end_line()
    }

    #[inline]
    fn end_line(&mut self) -> Result<()> {
        if self.field == 1 && self.buf.len() == self.record_start {
            // One empty cell: `""`, so that the line is not read as blank.
            self.buf.extend_from_slice(b"\"\"");
        }
        self.buf.push(b'\n');
        self.field = 0;
        if self.buf.len() >= self.limit {
            self.flush_buffer()?;
        }
        self.record_start = self.buf.len();
        Ok(())
    }

    fn flush_buffer(&mut self) -> Result<()> {
        self.out
            .write_all(&self.buf)
            .map_err(|e| Error::io("writing the output", &e))?;
        self.buf.clear();
        Ok(())
    }

    /// Number of data rows written so far.
    pub fn rows(&self) -> u64 {
        self.row
    }

    /// Flushes everything written to the underlying writer.
    pub fn finish(mut self) -> Result<()> {
        self.flush_buffer()?;
        self.out
            .flush()
            .map_err(|e| Error::io("writing the output", &e))
    }

    fn nan(&self) -> Error {
        let column = self
            .names
            .get(self.field)
            .map_or("?", String::as_str)
            .to_owned();
        Error::failure(format!(
            "internal error: the value of column `{column}` in data row {} is NaN; this is a bug, \
             please report it with the command line",
            self.row + 1
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(f: impl FnOnce(&mut CsvOut<'_>) -> Result<()>) -> Result<String> {
        let mut buf = Vec::new();
        {
            let mut out = CsvOut::new(Box::new(&mut buf));
            f(&mut out)?;
            out.finish()?;
        }
        Ok(String::from_utf8(buf).unwrap())
    }

    #[test]
    fn number_format() {
        let s = table(|o| {
            o.header(&["a", "b", "c", "d", "e", "f", "g"])?;
            o.f64(0.135)?;
            o.f64(100.0)?;
            o.f64(f64::INFINITY)?;
            o.ext(ExtReal::NegInfinity)?;
            o.opt_f64(None)?;
            o.f64(1.5e-7)?;
            o.u64(273)?;
            o.end_row()
        })
        .unwrap();
        assert_eq!(s, "a,b,c,d,e,f,g\n0.135,100.0,inf,-inf,,1.5e-7,273\n");
    }

    #[test]
    fn floats_round_trip_exactly() {
        // Bit patterns spread over every exponent (a fixed xorshift walk),
        // the extremes and subnormals: each cell re-reads as the same f64.
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut values = vec![
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -1e300,
            1e-300,
            0.1,
            1e16,
        ];
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f64::from_bits(x);
            if v.is_finite() {
                values.push(v);
            }
        }
        let s = table(|o| {
            o.header(&["v"])?;
            for &v in &values {
                o.f64(v)?;
                o.end_row()?;
            }
            Ok(())
        })
        .unwrap();
        for (line, &v) in s.lines().skip(1).zip(&values) {
            assert_eq!(line.parse::<f64>().unwrap(), v, "{line}");
        }
    }

    #[test]
    fn nan_is_an_internal_error_naming_the_cell() {
        let e = table(|o| {
            o.header(&["x", "y"])?;
            o.f64(1.0)?;
            o.f64(f64::NAN)?;
            o.end_row()
        })
        .unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::Failure);
        assert!(e.message().contains("column `y` in data row 1"), "{e}");
    }

    #[test]
    fn text_is_quoted_when_needed() {
        let s = table(|o| {
            o.header(&["t"])?;
            o.str("a, b")?;
            o.end_row()
        })
        .unwrap();
        assert_eq!(s, "t\n\"a, b\"\n");
    }

    #[test]
    fn same_bytes_as_the_csv_crate() {
        // Every kind of cell, against the csv crate's own writer.
        let texts = ["plain", "a,b", "say \"hi\"", "two\nlines", "", "cr\r"];
        let mine = table(|o| {
            o.header(&["h1", "h,2"])?;
            for t in texts {
                o.str(t)?;
                o.f64(-0.0)?;
                o.end_row()?;
            }
            o.empty()?;
            o.empty()?;
            o.end_row()
        })
        .unwrap();
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(["h1", "h,2"]).unwrap();
        for t in texts {
            w.write_record([t, "0.0"]).unwrap();
        }
        w.write_record(["", ""]).unwrap();
        let theirs = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(mine, theirs);
    }

    #[test]
    fn a_record_of_one_empty_cell_is_quoted() {
        let s = table(|o| {
            o.header(&["only"])?;
            o.empty()?;
            o.end_row()?;
            o.f64(1.0)?;
            o.end_row()
        })
        .unwrap();
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(["only"]).unwrap();
        w.write_record([""]).unwrap();
        w.write_record(["1.0"]).unwrap();
        assert_eq!(s, String::from_utf8(w.into_inner().unwrap()).unwrap());
    }

    #[test]
    fn large_tables_are_flushed_in_pieces_and_complete() {
        let s = table(|o| {
            o.header(&["i", "x"])?;
            for i in 0..20_000u64 {
                o.u64(i)?;
                o.f64(i as f64 * 0.1)?;
                o.end_row()?;
            }
            Ok(())
        })
        .unwrap();
        let mut r = csv::Reader::from_reader(s.as_bytes());
        let mut n = 0u64;
        for (i, rec) in r.records().enumerate() {
            let rec = rec.unwrap();
            assert_eq!(rec[0].parse::<u64>().unwrap(), i as u64);
            assert_eq!(rec[1].parse::<f64>().unwrap(), i as f64 * 0.1);
            n += 1;
        }
        assert_eq!(n, 20_000);
    }
}
