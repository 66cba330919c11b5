//! Tiny bounded linear least squares on Gram matrices.
//!
//! For fixed shape parameters the model is linear in its coefficients
//! (ρd, ρs): minimise ‖A x − y‖²_W over a box lo ≤ x ≤ hi. With the Gram
//! matrix G = AᵀWA, r = AᵀWy and yy = yᵀWy the error is
//! yy − 2 xᵀr + xᵀGx. For the two or three unknowns here the exact solution
//! is found by enumerating active sets: every variable free, at its lower or
//! at its upper bound (3ⁿ cases), the free ones solved by a Cholesky
//! factorisation on the stack, the best
//! feasible case kept. That is exact (the problem is convex) and cheap.

/// A bounded least-squares problem of `n` ≤ 3 unknowns in Gram form.
#[derive(Debug, Clone, Copy)]
pub struct Gram<const N: usize> {
    /// AᵀWA.
    pub g: [[f64; N]; N],
    /// AᵀWy.
    pub r: [f64; N],
    /// yᵀWy.
    pub yy: f64,
}

impl<const N: usize> Default for Gram<N> {
    fn default() -> Self {
        Gram {
            g: [[0.0; N]; N],
            r: [0.0; N],
            yy: 0.0,
        }
    }
}

impl<const N: usize> Gram<N> {
    /// Error yy − 2 xᵀr + xᵀGx at `x`, floored at 0 (rounding).
    #[must_use]
    pub fn sse(&self, x: &[f64; N]) -> f64 {
        let mut s = self.yy;
        for i in 0..N {
            s -= 2.0 * x[i] * self.r[i];
            for j in 0..N {
                s += x[i] * self.g[i][j] * x[j];
            }
        }
        s.max(0.0)
    }

    /// Adds another accumulation.
    pub fn add(&mut self, o: &Self) {
        for i in 0..N {
            self.r[i] += o.r[i];
            for j in 0..N {
                self.g[i][j] += o.g[i][j];
            }
        }
        self.yy += o.yy;
    }

    /// The minimiser over `lo ≤ x ≤ hi`, with `fixed[i] = Some(v)` pinning x_i
    /// to v. Returns (x, error).
    #[must_use]
    pub fn solve_box(
        &self,
        lo: &[f64; N],
        hi: &[f64; N],
        fixed: &[Option<f64>; N],
    ) -> ([f64; N], f64) {
        let mut best: Option<([f64; N], f64)> = None;
        let cases = 3usize.pow(N as u32);
        'case: for case in 0..cases {
            // state per variable: 0 free, 1 at lo, 2 at hi (fixed ones: only case 0 used)
            let mut state = [0u8; N];
            let mut c = case;
            for s in state.iter_mut() {
                *s = (c % 3) as u8;
                c /= 3;
            }
            let mut x = [0.0; N];
            let mut free = Vec::with_capacity(N);
            for i in 0..N {
                match (fixed[i], state[i]) {
                    (Some(v), 0) => x[i] = v,
                    (Some(_), _) => continue 'case,
                    (None, 0) => free.push(i),
                    (None, 1) => x[i] = lo[i],
                    (None, _) => x[i] = hi[i],
                }
            }
            if !free.is_empty() {
                // the free block of G x = r, solved on the stack (k ≤ 3)
                let k = free.len();
                let mut a = [[0.0; 3]; 3];
                let mut b = [0.0; 3];
                for (p, &i) in free.iter().enumerate() {
                    let mut rhs = self.r[i];
                    for j in 0..N {
                        if !free.contains(&j) {
                            rhs -= self.g[i][j] * x[j];
                        }
                    }
                    b[p] = rhs;
                    for (q, &j) in free.iter().enumerate() {
                        a[p][q] = self.g[i][j];
                    }
                }
                // A singular sub-problem (an unused basis) has no unique interior
                // solution; the bound cases cover it.
                let Some(sol) = solve_spd(&a, &b, k) else {
                    continue;
                };
                for (p, &i) in free.iter().enumerate() {
                    let v = sol[p];
                    if v < lo[i] - 1e-12 || v > hi[i] + 1e-12 {
                        continue 'case;
                    }
                    x[i] = v.clamp(lo[i], hi[i]);
                }
            }
            let e = self.sse(&x);
            // a case better only by rounding (a basis whose Gram entries are
            // at the underflow level: a lobe no sample sees) does not replace
            // an earlier one, so such a coefficient stays at its lower bound
            let tie = 1e-14 * self.yy.abs();
            if best.is_none_or(|(_, be)| e < be - tie) {
                best = Some((x, e));
            }
        }
        // The all-at-bounds cases are always feasible, so `best` is set; fall
        // back to the lower bounds only to stay total.
        best.unwrap_or_else(|| {
            let mut x = *lo;
            for i in 0..N {
                if let Some(v) = fixed[i] {
                    x[i] = v;
                }
            }
            (x, self.sse(&x))
        })
    }
}

/// Solves the symmetric positive definite k × k system `a x = b` (k ≤ 3) by
/// Cholesky factorisation; `None` when it is not numerically positive
/// definite (a pivot below 10⁻¹⁴ of the largest diagonal entry).
fn solve_spd(a: &[[f64; 3]; 3], b: &[f64; 3], k: usize) -> Option<[f64; 3]> {
    let scale = (0..k).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let mut l = [[0.0; 3]; 3];
    for i in 0..k {
        for j in 0..=i {
            let mut s = a[i][j];
            for p in 0..j {
                s -= l[i][p] * l[j][p];
            }
            if i == j {
                if s <= 1e-14 * scale {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = [0.0; 3];
    for i in 0..k {
        let mut s = b[i];
        for p in 0..i {
            s -= l[i][p] * y[p];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [0.0; 3];
    for i in (0..k).rev() {
        let mut s = y[i];
        for p in i + 1..k {
            s -= l[p][i] * x[p];
        }
        x[i] = s / l[i][i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gram2(rows: &[([f64; 2], f64)]) -> Gram<2> {
        let mut g = Gram::<2>::default();
        for (a, y) in rows {
            for i in 0..2 {
                g.r[i] += a[i] * y;
                for j in 0..2 {
                    g.g[i][j] += a[i] * a[j];
                }
            }
            g.yy += y * y;
        }
        g
    }

    #[test]
    fn interior_and_bounded_solutions() {
        // y = 0.3 a0 + 0.6 a1 exactly
        let rows: Vec<_> = (0..10)
            .map(|k| {
                let a = [1.0, k as f64 * 0.1];
                (a, 0.3 * a[0] + 0.6 * a[1])
            })
            .collect();
        let g = gram2(&rows);
        let (x, e) = g.solve_box(&[0.0; 2], &[1.0; 2], &[None, None]);
        // the Gram form's error cancels to ~1e-16 of yᵀy (≈ 3.6 here)
        assert!(
            (x[0] - 0.3).abs() < 1e-12 && (x[1] - 0.6).abs() < 1e-12 && e < 1e-14,
            "{x:?} {e}"
        );
        // with an upper bound of 0.5 on x1 the solution sits on it
        let (x, _) = g.solve_box(&[0.0; 2], &[1.0, 0.5], &[None, None]);
        assert_eq!(x[1], 0.5);
        // fixed x0
        let (x, _) = g.solve_box(&[0.0; 2], &[1.0; 2], &[Some(0.3), None]);
        assert_eq!(x[0], 0.3);
        assert!((x[1] - 0.6).abs() < 1e-12);
        // an unused basis (all zero column): no NaN, x1 at a bound
        let rows: Vec<_> = (0..5).map(|k| ([1.0, 0.0], 0.2 + 0.0 * k as f64)).collect();
        let (x, _) = gram2(&rows).solve_box(&[0.0; 2], &[1.0; 2], &[None, None]);
        assert!((x[0] - 0.2).abs() < 1e-12 && x[1].is_finite());
    }
}
