//! Data-parallel helpers that fall back to plain loops without the
//! `parallel` feature.

/// `(0..n).map(f).collect()`, in parallel chunks when the `parallel`
/// feature is on and `n` is large.
pub fn map_collect<T, F>(n: usize, f: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize) -> T + Sync + Send,
{
    #[cfg(feature = "parallel")]
    {
        if n >= 1 << 15 {
            use rayon::prelude::*;
            return (0..n)
                .into_par_iter()
                .with_min_len(1 << 13)
                .map(f)
                .collect();
        }
    }
    (0..n).map(f).collect()
}

/// `(a(), b())`, the two run in parallel when the `parallel` feature is on.
pub fn join<RA, RB>(a: impl FnOnce() -> RA + Send, b: impl FnOnce() -> RB + Send) -> (RA, RB)
where
    RA: Send,
    RB: Send,
{
    #[cfg(feature = "parallel")]
    {
        rayon::join(a, b)
    }
    #[cfg(not(feature = "parallel"))]
    {
        (a(), b())
    }
}

/// `(0..n).map(f).collect()` with one task per item (in parallel when the
/// `parallel` feature is on): for a few heavy items, such as the albedo
/// quadratures of a report.
pub fn map_each<T, F>(n: usize, f: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize) -> T + Sync + Send,
{
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..n).into_par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..n).map(f).collect()
    }
}

/// Fills `out` chunk by chunk: `f(start, chunk)` writes the items
/// `start..start + chunk.len()` (chunks in parallel when enabled).
pub fn fill_chunks<T, F>(out: &mut [T], chunk: usize, f: F)
where
    T: Send,
    F: Fn(usize, &mut [T]) + Sync + Send,
{
    let chunk = chunk.max(1);
    #[cfg(feature = "parallel")]
    {
        if out.len() > chunk {
            use rayon::prelude::*;
            out.par_chunks_mut(chunk)
                .enumerate()
                .for_each(|(i, c)| f(i * chunk, c));
            return;
        }
    }
    for (i, c) in out.chunks_mut(chunk).enumerate() {
        f(i * chunk, c);
    }
}

/// Fills `K` columns of one length chunk by chunk: `f(start, chunks)`
/// writes the rows `start..start + len` of every column, `chunks[k]` being
/// column `k`'s (chunks in parallel when enabled). For a table built column
/// by column without a temporary of rows.
///
/// # Panics
/// When the columns differ in length.
pub fn fill_columns<const K: usize, F>(mut cols: [&mut [f64]; K], chunk: usize, f: F)
where
    F: Fn(usize, [&mut [f64]; K]) + Sync + Send,
{
    let n = cols.first().map_or(0, |c| c.len());
    assert!(
        cols.iter().all(|c| c.len() == n),
        "columns differ in length"
    );
    let chunk = chunk.max(1);
    #[cfg(feature = "parallel")]
    {
        if n > chunk {
            rayon::scope(|s| {
                let f = &f;
                for start in (0..n).step_by(chunk) {
                    let heads = split_front(&mut cols, chunk.min(n - start));
                    s.spawn(move |_| f(start, heads));
                }
            });
            return;
        }
    }
    for start in (0..n).step_by(chunk) {
        let heads = split_front(&mut cols, chunk.min(n - start));
        f(start, heads);
    }
}

/// The first `take` rows of every column, split off the front of `cols`.
fn split_front<'a, const K: usize>(
    cols: &mut [&'a mut [f64]; K],
    take: usize,
) -> [&'a mut [f64]; K] {
    std::array::from_fn(|k| {
        let (head, tail) = std::mem::take(&mut cols[k]).split_at_mut(take);
        cols[k] = tail;
        head
    })
}

/// Applies `f` to consecutive chunks of `0..n` (in parallel when enabled)
/// and combines the results with `combine` in chunk order; `empty` is the
/// neutral value. The order is fixed, whatever the threads' schedule, so a
/// floating-point sum comes out the same bit for bit from run to run (a
/// parallel tree reduction combines its parts in an order that follows the
/// work stealing).
pub fn chunked_reduce<T, F, C>(
    n: usize,
    chunk: usize,
    empty: impl Fn() -> T + Sync + Send,
    f: F,
    combine: C,
) -> T
where
    T: Send,
    F: Fn(std::ops::Range<usize>) -> T + Sync + Send,
    C: Fn(T, T) -> T + Sync + Send,
{
    let chunk = chunk.max(1);
    let chunks = n.div_ceil(chunk);
    #[cfg(feature = "parallel")]
    {
        if chunks > 1 {
            use rayon::prelude::*;
            let parts: Vec<T> = (0..chunks)
                .into_par_iter()
                .map(|i| f(i * chunk..((i + 1) * chunk).min(n)))
                .collect();
            return parts.into_iter().fold(empty(), combine);
        }
    }
    (0..chunks).fold(empty(), |acc, i| {
        combine(acc, f(i * chunk..((i + 1) * chunk).min(n)))
    })
}

#[cfg(test)]
mod tests {
    use super::{chunked_reduce, fill_columns};

    /// Every row of every column is written once, with the row's own
    /// index, for lengths below, at and above a chunk and for none.
    #[test]
    fn fill_columns_writes_each_row_once_in_its_column() {
        for (n, chunk) in [
            (0, 64),
            (5, 64),
            (64, 64),
            (65, 64),
            (100_003, 1000),
            (9, 0),
        ] {
            let (mut a, mut b, mut c) = (vec![-1.0; n], vec![-1.0; n], vec![-1.0; n]);
            fill_columns(
                [&mut a[..], &mut b[..], &mut c[..]],
                chunk,
                |start, [x, y, z]| {
                    assert!(x.len() == y.len() && y.len() == z.len() && !x.is_empty());
                    for j in 0..x.len() {
                        let k = (start + j) as f64;
                        x[j] += 1.0 + k;
                        y[j] += 1.0 + 2.0 * k;
                        z[j] += 1.0 + 3.0 * k;
                    }
                },
            );
            for k in 0..n {
                let kf = k as f64;
                assert_eq!(
                    (a[k], b[k], c[k]),
                    (kf, 2.0 * kf, 3.0 * kf),
                    "n = {n}, row {k}"
                );
            }
        }
    }

    /// Chunk sums combined in chunk order, from 0, whatever the schedule:
    /// on values whose sum depends on the order of its additions (sizes
    /// from 10⁻⁸ to 10⁸), every run equals that fold bit for bit (a tree
    /// reduction's order differs from it).
    #[test]
    fn chunked_reduce_combines_in_chunk_order() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let x: Vec<f64> = (0..200_000)
            .map(|_| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                let u = (state >> 11) as f64 / (1u64 << 53) as f64;
                (u - 0.5) * 10f64.powf(16.0 * u - 8.0)
            })
            .collect();
        let chunk = 1000;
        let sum = |r: std::ops::Range<usize>| x[r].iter().sum::<f64>();
        let parts: Vec<f64> = x.chunks(chunk).map(|c| c.iter().sum()).collect();
        let want = parts.iter().fold(0.0, |a, b| a + b);
        // the order matters for these values
        let reversed = parts.iter().rev().fold(0.0, |a, b| a + b);
        assert_ne!(want.to_bits(), reversed.to_bits());
        for _ in 0..20 {
            let got = chunked_reduce(x.len(), chunk, || 0.0, sum, |a, b| a + b);
            assert_eq!(got.to_bits(), want.to_bits(), "{got:e} vs {want:e}");
        }
    }
}
