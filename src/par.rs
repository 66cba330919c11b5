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

/// Applies `f` to consecutive chunks of `0..n` (in parallel when enabled)
/// and combines the results with `combine`; `empty` is the neutral value.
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
            return (0..chunks)
                .into_par_iter()
                .map(|i| f(i * chunk..((i + 1) * chunk).min(n)))
                .reduce(&empty, &combine);
        }
    }
    (0..chunks).fold(empty(), |acc, i| {
        combine(acc, f(i * chunk..((i + 1) * chunk).min(n)))
    })
}
