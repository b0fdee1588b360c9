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

/// Copies `s` (a number's text: at most 24 bytes, so longer ones are cut,
/// which never happens) to the front of `a` and of `b` (each at least 24
/// bytes) and returns its length.
///
/// Two loads of a fixed size that overlap in the middle, each stored to
/// both places, instead of a copy of `s.len()` bytes: that is a call to
/// `memcpy` per number (11 % of a large sweep's profile), and reading `a`
/// back to copy it to `b` waits for the stores just made to it
/// (docs/benchmarks.md, "`eca sweep`: copies of a fixed size").
#[inline]
fn copy_short(a: &mut [u8], b: &mut [u8], s: &[u8]) -> usize {
    let n = s.len().min(24);
    let s = &s[..n];
    /// Loads `s[..K]` and `s[n - K..]`, and stores them at the same places
    /// of `a` and `b`.
    macro_rules! halves {
        ($k:literal) => {{
            let head: [u8; $k] = s[..$k].try_into().unwrap_or([0; $k]);
            let tail: [u8; $k] = s[n - $k..].try_into().unwrap_or([0; $k]);
            a[..$k].copy_from_slice(&head);
            b[..$k].copy_from_slice(&head);
            a[n - $k..n].copy_from_slice(&tail);
            b[n - $k..n].copy_from_slice(&tail);
        }};
    }
    match n {
        16.. => {
            let head: [u8; 16] = s[..16].try_into().unwrap_or([0; 16]);
            let tail: [u8; 8] = s[n - 8..].try_into().unwrap_or([0; 8]);
            a[..16].copy_from_slice(&head);
            b[..16].copy_from_slice(&head);
            a[n - 8..n].copy_from_slice(&tail);
            b[n - 8..n].copy_from_slice(&tail);
        }
        8..16 => halves!(8),
        4..8 => halves!(4),
        _ => {
            for (k, &c) in s.iter().enumerate() {
                a[k] = c;
                b[k] = c;
            }
        }
    }
    n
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
    /// The output buffer: `buf[..pos]` is written, `buf[pos..]` is room
    /// (already initialised, so that a cell is stored with copies of a
    /// fixed size; see [`CsvOut::room`]).
    buf: Vec<u8>,
    pos: usize,
    quoting: csv_core::Writer,
    floats: zmij::Buffer,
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

/// Least growth of the buffer's initialised room ([`CsvOut::room`]).
const GROW: usize = 1 << 12;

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
            pos: 0,
            quoting: csv_core::WriterBuilder::new()
                .quote_style(csv_core::QuoteStyle::Necessary)
                .build(),
            floats: zmij::Buffer::new(),
            names: Vec::new(),
            field: 0,
            record_start: 0,
            row: 0,
            limit: BUFFER,
            cache: Vec::new(),
        }
    }

    /// A fragment of a table formatted in memory ([`CsvOut::fragment`]
    /// without a writer): the rows are formatted into `buf` (its contents
    /// are overwritten; its memory is reused, so give it the capacity the
    /// rows need) and stay there until [`CsvOut::into_rows`] hands them
    /// over, so they are not copied from one buffer to another. A caller
    /// formatting many fragments hands the buffers of those it has written
    /// back in: memory already touched is faster to write than fresh
    /// pages.
    ///
    /// ```
    /// use eca_io::csv::CsvOut;
    /// let names = ["z".to_string(), "n".to_string()];
    /// let mut frag = CsvOut::memory_fragment(&names, 0, Vec::with_capacity(64));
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
    pub fn memory_fragment(names: &[String], first_row: u64, buf: Vec<u8>) -> CsvOut<'static> {
        let mut o = CsvOut::fragment_in(Box::new(std::io::sink()), names, first_row, buf);
        o.limit = usize::MAX;
        o
    }

    /// The rows of a [`CsvOut::memory_fragment`] (of any writer: what its
    /// buffer holds and has not written out).
    pub fn into_rows(mut self) -> Vec<u8> {
        self.buf.truncate(self.pos);
        self.buf
    }

    /// A writer of a fragment of a table: rows only, no header, the column
    /// `names` and the number of the fragment's first data row (0-based)
    /// given so that a bad cell is named as in the whole table. Append the
    /// finished fragment to the table with [`CsvOut::append_rows`].
    pub fn fragment(out: Box<dyn Write + 'w>, names: &[String], first_row: u64) -> CsvOut<'w> {
        CsvOut::fragment_in(out, names, first_row, Vec::with_capacity(BUFFER + 1024))
    }

    /// [`CsvOut::fragment`] formatting into `buf`.
    fn fragment_in(
        out: Box<dyn Write + 'w>,
        names: &[String],
        first_row: u64,
        buf: Vec<u8>,
    ) -> CsvOut<'w> {
        let mut o = CsvOut::with_buffer(out, buf);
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
            self.put(bytes);
            if self.pos >= BUFFER {
                self.flush_buffer()?;
            }
        }
        self.record_start = self.pos;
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

    /// Makes room for `n` more bytes: `buf[pos..pos + n]` exists.
    #[inline]
    fn room(&mut self, n: usize) {
        if self.buf.len() - self.pos < n {
            self.grow(n);
        }
    }

    /// The buffer's room, grown by [`GROW`] bytes or more: within the
    /// capacity, only as far as the rows reach (a reused buffer's bytes up
    /// to its last rows are initialised already, and the rest of a
    /// generous capacity is neither zeroed nor touched); beyond it, by
    /// doubling.
    #[cold]
    fn grow(&mut self, n: usize) {
        let need = self.pos + n;
        let cap = self.buf.capacity();
        let len = if need <= cap {
            (self.buf.len() + GROW).max(need).min(cap)
        } else {
            need.max(2 * cap).max(GROW)
        };
        self.buf.resize(len, 0);
    }

    /// Appends `bytes`.
    #[inline]
    fn put(&mut self, bytes: &[u8]) {
        self.room(bytes.len());
        self.buf[self.pos..self.pos + bytes.len()].copy_from_slice(bytes);
        self.pos += bytes.len();
    }

    /// Starts a cell: the delimiter before every cell but the first.
    #[inline]
    fn sep(&mut self) {
        if self.field > 0 {
            self.room(1);
            self.buf[self.pos] = b',';
            self.pos += 1;
        }
        self.field += 1;
    }

    /// A cell that never needs quoting (a number or `inf`).
    #[inline]
    fn raw(&mut self, bytes: &[u8]) {
        self.sep();
        self.put(bytes);
    }

    /// Starts a cell of at most 24 bytes: room for it and its delimiter,
    /// the delimiter; returns where the cell's text goes (24 bytes of room
    /// follow).
    #[inline]
    fn start_short(&mut self) -> usize {
        self.room(25);
        self.sep();
        self.pos
    }

    /// A cell of at most 24 bytes that never needs quoting (an integer),
    /// stored with copies of a fixed size.
    #[inline]
    fn short(&mut self, text: &[u8]) {
        let at = self.start_short();
        // No column cache for integers: the second copy goes to a scratch
        // array that is then dropped.
        let mut scratch = [0u8; 24];
        self.pos = at + copy_short(&mut self.buf[at..at + 24], &mut scratch, text);
    }

    /// A text cell, quoted when needed.
    fn text(&mut self, bytes: &[u8]) {
        self.sep();
        if self.quoting.should_quote(bytes) {
            // At most 2 + 2·len bytes: every byte a doubled quote.
            self.room(2 + 2 * bytes.len());
            let at = self.pos;
            self.buf[at] = b'"';
            let (_, _, n) = csv_core::quote(bytes, &mut self.buf[at + 1..], b'"', b'\\', true);
            self.buf[at + 1 + n] = b'"';
            self.pos = at + 2 + n;
        } else {
            self.put(bytes);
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
            let at = self.start_short();
            let out = &mut self.buf[at..at + 24];
            let c = &mut self.cache[slot];
            if c.len != 0 && c.bits == bits {
                // The whole 24-byte text, then the length: a copy of a
                // fixed size is a few vector moves, one of a variable size
                // a call.
                out.copy_from_slice(&c.text);
            } else {
                let s = self.floats.format_finite(v).as_bytes();
                c.len = copy_short(&mut c.text, out, s) as u8;
                c.bits = bits;
            }
            self.pos = at + c.len as usize;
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
        let mut ints = itoa::Buffer::new();
        self.short(ints.format(v).as_bytes());
        Ok(())
    }

    /// A signed integer cell.
    #[inline]
    pub fn i64(&mut self, v: i64) -> Result<()> {
        let mut ints = itoa::Buffer::new();
        self.short(ints.format(v).as_bytes());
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
        if self.field == 1 && self.pos == self.record_start {
            // One empty cell: `""`, so that the line is not read as blank.
            self.put(b"\"\"");
        }
        self.put(b"\n");
        self.field = 0;
        if self.pos >= self.limit {
            self.flush_buffer()?;
        }
        self.record_start = self.pos;
        Ok(())
    }

    fn flush_buffer(&mut self) -> Result<()> {
        self.out
            .write_all(&self.buf[..self.pos])
            .map_err(|e| Error::io("writing the output", &e))?;
        self.pos = 0;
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
    fn numbers_of_every_length_are_written_whole() {
        // Texts of every length from 1 to 24 bytes (the copies of a fixed
        // size overlap differently for each length): floats of 3 to 24
        // bytes, integers of 1 to 20. Each is written after a different
        // one in its column (formatted) and after itself (copied from the
        // column's last text), in a fragment whose buffer holds stale
        // bytes and is too small, so that it also grows.
        let mut floats = vec![
            1.0,
            -2.5,
            0.125,
            -0.0625,
            1e-7,
            123456.75,
            -1.2345678901234567e-300,
            -1.234567890123456e-30,
            1.234567890123456e-30,
        ];
        for k in 1..=17 {
            floats.push(-(10f64.powi(k) + 0.5) / 3.0);
            floats.push(f64::from_bits(0x3ff0_0000_0000_0001 + k as u64) * 1e-300);
        }
        let ints: Vec<i64> = (0..19)
            .map(|k| -(10i64.pow(k as u32)) - 7)
            .chain([i64::MIN, i64::MAX, 0, 5])
            .collect();
        let names = ["x".to_string(), "n".to_string(), "i".to_string()];
        let mut frag = CsvOut::memory_fragment(&names, 0, vec![b'#'; 40]);
        let mut expected = String::new();
        let lengths: std::collections::BTreeSet<usize> = floats
            .iter()
            .map(|&v| format_f64(v).map_or(0, |t| t.len()))
            .chain(ints.iter().map(|i| i.to_string().len()))
            .chain((0..64).map(|k| (u64::MAX >> k).to_string().len()))
            .collect();
        assert!(
            (1..=24).all(|n| lengths.contains(&n)),
            "lengths covered: {lengths:?}"
        );
        assert!(floats.iter().any(|&v| format_f64(v).unwrap().len() == 24));
        for (k, &v) in floats.iter().enumerate() {
            let i = ints[k % ints.len()];
            let n = u64::MAX >> (k % 64);
            for _ in 0..2 {
                frag.f64(v).unwrap();
                frag.u64(n).unwrap();
                frag.i64(i).unwrap();
                frag.end_row().unwrap();
                let t = format_f64(v).unwrap();
                expected.push_str(&format!("{t},{n},{i}\n"));
            }
        }
        let rows = frag.into_rows();
        assert_eq!(String::from_utf8(rows.clone()).unwrap(), expected);
        // The buffer handed back in: its stale rows are overwritten.
        let mut again = CsvOut::memory_fragment(&names, 0, rows);
        again.f64(0.5).unwrap();
        again.str("a,b").unwrap();
        again.empty().unwrap();
        again.end_row().unwrap();
        assert_eq!(again.into_rows(), b"0.5,\"a,b\",\n");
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
