//! The formatting floor of a CSV table (`bench/cli_sweep.sh`,
//! docs/benchmarks.md "Issue 18"): reads a table, keeps its numeric cells,
//! and times formatting only those numbers with `zmij` into one buffer on
//! one thread, with a comma after each. No table logic, no writing: what
//! any writer of those bytes must spend at least.
//!
//! ```sh
//! cargo run --release -p eca-io --example format_floor -- /tmp/eca_sweep.csv
//! ```

use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Some(path) = std::env::args().nth(1) else {
        return Err("usage: format_floor TABLE.csv".into());
    };
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read `{path}`: {e}"))?;
    let values: Vec<f64> = text
        .lines()
        .skip(1)
        .flat_map(|l| l.split(',').filter_map(|c| c.parse::<f64>().ok()))
        .collect();
    println!(
        "{path}: {} bytes, {} numeric cells",
        text.len(),
        values.len()
    );
    let mut best = f64::INFINITY;
    let mut out: Vec<u8> = Vec::with_capacity(text.len() + 1024);
    for _ in 0..5 {
        out.clear();
        let t = Instant::now();
        let mut buf = zmij::Buffer::new();
        for &v in &values {
            out.extend_from_slice(buf.format(v).as_bytes());
            out.push(b',');
        }
        best = best.min(t.elapsed().as_secs_f64());
        std::hint::black_box(&out);
    }
    println!(
        "formatting the numbers: {:.1} ms (best of 5, one thread; {:.1} ns per number)",
        best * 1e3,
        best * 1e9 / values.len().max(1) as f64
    );
    Ok(())
}
