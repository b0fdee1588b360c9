//! The formatting floor of a CSV table (`bench/cli_sweep.sh`,
//! docs/benchmarks.md "Issue 18"): reads a table, keeps its numeric cells,
//! and times formatting only those numbers with `zmij` into one buffer on
//! one thread, with a comma after each. No table logic, no writing: what
//! any writer of those bytes must spend at least.
//!
//! It prints three floors, each the best of 5 runs on one thread:
//!
//! * every number formatted;
//! * only the numbers that differ from the one above them in their column
//!   formatted, the others copied from the text of the one above (what a
//!   writer that keeps each column's last text, as [`eca_io::csv::CsvOut`]
//!   does, must spend at least);
//! * the table's bytes copied into a buffer (no formatting at all).
//!
//! ```sh
//! cargo run --release -p eca-io --example format_floor -- /tmp/eca_sweep.csv
//! ```

use std::time::Instant;

/// The best of 5 runs of `f`, in seconds.
fn best_of_5(mut f: impl FnMut()) -> f64 {
    (0..5)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Some(path) = std::env::args().nth(1) else {
        return Err("usage: format_floor TABLE.csv".into());
    };
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read `{path}`: {e}"))?;
    // Each row's numeric cells, with their column.
    let rows: Vec<Vec<(usize, f64)>> = text
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter_map(|(k, c)| c.parse::<f64>().ok().map(|v| (k, v)))
                .collect()
        })
        .collect();
    // Fields as split at commas (a quoted comma makes more than the
    // header's): the most of any row.
    let columns = rows
        .iter()
        .filter_map(|r| r.last().map(|&(k, _)| k + 1))
        .max()
        .unwrap_or(0);
    let values: Vec<f64> = rows.iter().flatten().map(|&(_, v)| v).collect();
    let mut above: Vec<Option<u64>> = vec![None; columns];
    let mut distinct = 0usize;
    for &(k, v) in rows.iter().flatten() {
        if above[k] != Some(v.to_bits()) {
            distinct += 1;
            above[k] = Some(v.to_bits());
        }
    }
    println!(
        "{path}: {} bytes, {} numeric cells, {distinct} of them differ from the one above",
        text.len(),
        values.len()
    );
    let mut out: Vec<u8> = Vec::with_capacity(text.len() + 1024);
    let all = best_of_5(|| {
        out.clear();
        let mut buf = zmij::Buffer::new();
        for &v in &values {
            out.extend_from_slice(buf.format(v).as_bytes());
            out.push(b',');
        }
        std::hint::black_box(&out);
    });
    let changed = best_of_5(|| {
        out.clear();
        let mut buf = zmij::Buffer::new();
        let mut last: Vec<(u64, String)> = vec![(u64::MAX, String::new()); columns];
        for &(k, v) in rows.iter().flatten() {
            let l = &mut last[k];
            if l.0 != v.to_bits() {
                l.0 = v.to_bits();
                l.1.clear();
                l.1.push_str(buf.format(v));
            }
            out.extend_from_slice(l.1.as_bytes());
            out.push(b',');
        }
        std::hint::black_box(&out);
    });
    let copy = best_of_5(|| {
        out.clear();
        out.extend_from_slice(text.as_bytes());
        std::hint::black_box(&out);
    });
    let per = |t: f64, n: usize| t * 1e9 / n.max(1) as f64;
    println!(
        "formatting the numbers: {:.1} ms (best of 5, one thread; {:.1} ns per number)",
        all * 1e3,
        per(all, values.len())
    );
    println!(
        "formatting only those that differ from the one above: {:.1} ms ({:.1} ns per cell)",
        changed * 1e3,
        per(changed, values.len())
    );
    println!("copying the bytes: {:.1} ms", copy * 1e3);
    Ok(())
}
