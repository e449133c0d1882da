//! Symmetric banded matrices and their LDLᵀ factors, solved for many right-hand sides at once.
//!
//! Vectors are lane-major: entry `i` of lane `l` is `x[i * lanes + l]`, so the inner loops run
//! over instances with unit stride and vectorise.

use std::ops::Range;

use crate::real::Real;

/// A symmetric matrix stored by its lower band: `lower[i][k] = A[i][i-k]`, `k = 0..=bandwidth`.
#[derive(Clone, Debug, PartialEq)]
pub struct BandedMatrix {
    pub n: usize,
    pub bandwidth: usize,
    lower: Vec<f64>,
}

impl BandedMatrix {
    pub fn zeros(n: usize, bandwidth: usize) -> Self {
        BandedMatrix {
            n,
            bandwidth,
            lower: vec![0.0; n * (bandwidth + 1)],
        }
    }

    /// A[i][j] for |i − j| ≤ bandwidth (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        let k = i - j;
        if k > self.bandwidth {
            0.0
        } else {
            self.lower[i * (self.bandwidth + 1) + k]
        }
    }

    /// Adds `v` to A[i][j] (and so to A[j][i]).
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        let k = i - j;
        assert!(k <= self.bandwidth, "entry ({i},{j}) outside the band");
        self.lower[i * (self.bandwidth + 1) + k] += v;
    }

    /// a·self + b·other, both of the same shape.
    pub fn combine(&self, a: f64, other: &BandedMatrix, b: f64) -> BandedMatrix {
        assert_eq!((self.n, self.bandwidth), (other.n, other.bandwidth));
        BandedMatrix {
            n: self.n,
            bandwidth: self.bandwidth,
            lower: self
                .lower
                .iter()
                .zip(&other.lower)
                .map(|(x, y)| a * x + b * y)
                .collect(),
        }
    }

    /// Adds a diagonal.
    pub fn add_diagonal(&mut self, d: &[f64]) {
        for (i, &v) in d.iter().enumerate() {
            self.add(i, i, v);
        }
    }

    pub fn to_dense(&self) -> Vec<Vec<f64>> {
        (0..self.n)
            .map(|i| (0..self.n).map(|j| self.get(i, j)).collect())
            .collect()
    }

    /// y = A·x for one vector, in f64.
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|i| {
                let lo = i.saturating_sub(self.bandwidth);
                let hi = (i + self.bandwidth).min(self.n - 1);
                (lo..=hi).map(|j| self.get(i, j) * x[j]).sum()
            })
            .collect()
    }

    /// LDLᵀ factorisation; fails if a pivot is not positive (the matrix is not SPD).
    pub fn factor(&self) -> Option<BandedFactor<f64>> {
        let (n, bw) = (self.n, self.bandwidth);
        let stride = bw.max(1);
        let mut l = vec![0.0; n * stride];
        let mut d = vec![0.0; n];
        // Row i's L[i][m]·D[m] for m = lo..i (index m − lo), formed as each L[i][m] is: the
        // same product, in the same order, as L[i][m]·D[m]·L[j][m] evaluates left to right.
        let mut scaled = vec![0.0; stride];
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let row = &self.lower[i * (bw + 1)..(i + 1) * (bw + 1)];
            for j in lo..i {
                // L[i][j] = (A[i][j] − Σ_{m<j} L[i][m] D[m] L[j][m]) / D[j]
                let mut s = row[i - j];
                let mlo = lo.max(j.saturating_sub(bw));
                let lj = &l[j * stride..(j + 1) * stride];
                for m in mlo..j {
                    s -= scaled[m - lo] * lj[j - m - 1];
                }
                let lij = s / d[j];
                l[i * stride + (i - j - 1)] = lij;
                scaled[j - lo] = lij * d[j];
            }
            let mut s = row[0];
            for m in lo..i {
                let lim = l[i * stride + (i - m - 1)];
                s -= lim * lim * d[m];
            }
            if s <= 0.0 || !s.is_finite() {
                return None;
            }
            d[i] = s;
        }
        Some(BandedFactor {
            n,
            bandwidth: bw,
            l,
            inv_d: d.iter().map(|x| 1.0 / x).collect(),
        })
    }
}

/// The LDLᵀ factor of a symmetric banded matrix: `l[i*bw + k-1] = L[i][i-k]`, `inv_d[i] = 1/D[i]`.
#[derive(Clone, Debug)]
pub struct BandedFactor<R> {
    pub n: usize,
    pub bandwidth: usize,
    pub l: Vec<R>,
    pub inv_d: Vec<R>,
}

impl BandedFactor<f64> {
    pub fn cast<R: Real>(&self) -> BandedFactor<R> {
        BandedFactor {
            n: self.n,
            bandwidth: self.bandwidth,
            l: self.l.iter().map(|&x| R::of(x)).collect(),
            inv_d: self.inv_d.iter().map(|&x| R::of(x)).collect(),
        }
    }

    /// Solves A·x = b for one f64 vector: `solve_lanes`'s operations in its order, without
    /// its per-row slicing (the statics' solves are single vectors).
    pub fn solve_one(&self, b: &[f64]) -> Vec<f64> {
        let (n, bw) = (self.n, self.bandwidth);
        let mut x = b.to_vec();
        for i in 1..n {
            for k in 1..=bw.min(i) {
                x[i] -= self.l[i * bw + k - 1] * x[i - k];
            }
        }
        for (xi, inv) in x.iter_mut().zip(&self.inv_d) {
            *xi *= inv;
        }
        for i in (0..n.saturating_sub(1)).rev() {
            for k in 1..=bw.min(n - 1 - i) {
                x[i] -= self.l[(i + k) * bw + k - 1] * x[i + k];
            }
        }
        x
    }
}

impl<R: Real> BandedFactor<R> {
    /// Solves A·x = b in place for the lanes in `within` of `lanes` right-hand sides stored
    /// lane-major, the other lanes' rows left as they are (inlined, so that a caller under
    /// `simd::widest` gets its vector width).
    #[inline(always)]
    pub fn solve_lanes_within(&self, x: &mut [R], lanes: usize, within: Range<usize>) {
        self.solve_rows(x, lanes, within, None);
    }

    /// As `solve_lanes_within` for every lane, with lane l's last pivot replaced by
    /// `last_inv_d[l]`: a change of A[n−1][n−1] alone changes only the last pivot, so
    /// per-instance bit terms need no refactor.
    #[inline(always)]
    pub fn solve_lanes_last(&self, x: &mut [R], lanes: usize, last_inv_d: Option<&[R]>) {
        self.solve_rows(x, lanes, 0..lanes, last_inv_d);
    }

    /// The lanes in `within`, lane by lane the same operations in the same order whatever the
    /// range.
    #[inline(always)]
    fn solve_rows(
        &self,
        x: &mut [R],
        lanes: usize,
        within: Range<usize>,
        last_inv_d: Option<&[R]>,
    ) {
        let (n, bw) = (self.n, self.bandwidth);
        debug_assert_eq!(x.len(), n * lanes);
        // Row i's lanes in `within`, as offsets into x.
        let row = |i: usize| i * lanes + within.start..i * lanes + within.end;
        // Forward: L·y = b.
        for i in 1..n {
            for k in 1..=bw.min(i) {
                let lik = self.l[i * bw + k - 1];
                let (head, tail) = x.split_at_mut(i * lanes);
                let src = &head[row(i - k)];
                for (xi, &xj) in tail[row(0)].iter_mut().zip(src) {
                    *xi = *xi - lik * xj;
                }
            }
        }
        // Diagonal: D·z = y.
        for i in 0..n {
            let inv = self.inv_d[i];
            let dst = &mut x[row(i)];
            match last_inv_d {
                Some(last) if i == n - 1 => {
                    for (xi, &li) in dst.iter_mut().zip(&last[within.clone()]) {
                        *xi = *xi * li;
                    }
                }
                _ => {
                    for xi in dst {
                        *xi = *xi * inv;
                    }
                }
            }
        }
        // Backward: Lᵀ·x = z.
        for i in (0..n.saturating_sub(1)).rev() {
            for k in 1..=bw.min(n - 1 - i) {
                let lki = self.l[(i + k) * bw + k - 1];
                let (head, tail) = x.split_at_mut((i + 1) * lanes);
                let src = &tail[row(k - 1)];
                for (xi, &xj) in head[row(i)].iter_mut().zip(src) {
                    *xi = *xi - lki * xj;
                }
            }
        }
    }
}

/// A banded matrix cast to the step's precision, for y += s·A·x on lane-major vectors.
#[derive(Clone, Debug)]
pub struct BandedOperator<R> {
    pub n: usize,
    pub bandwidth: usize,
    /// `lower[i*(bw+1) + k] = A[i][i-k]`.
    pub lower: Vec<R>,
}

impl BandedMatrix {
    pub fn cast<R: Real>(&self) -> BandedOperator<R> {
        BandedOperator {
            n: self.n,
            bandwidth: self.bandwidth,
            lower: self.lower.iter().map(|&x| R::of(x)).collect(),
        }
    }
}

impl<R: Real> BandedOperator<R> {
    /// y += scale · A · x, lane-major.
    #[inline]
    pub fn mul_add_lanes(&self, x: &[R], y: &mut [R], scale: R, lanes: usize) {
        let (n, bw) = (self.n, self.bandwidth);
        let w = bw + 1;
        for i in 0..n {
            let yi = &mut y[i * lanes..(i + 1) * lanes];
            let d = scale * self.lower[i * w];
            for (yv, &xv) in yi.iter_mut().zip(&x[i * lanes..(i + 1) * lanes]) {
                *yv = *yv + d * xv;
            }
            for k in 1..=bw {
                if i >= k {
                    let a = scale * self.lower[i * w + k];
                    for (yv, &xv) in yi.iter_mut().zip(&x[(i - k) * lanes..(i - k + 1) * lanes]) {
                        *yv = *yv + a * xv;
                    }
                }
                if i + k < n {
                    let a = scale * self.lower[(i + k) * w + k];
                    for (yv, &xv) in yi.iter_mut().zip(&x[(i + k) * lanes..(i + k + 1) * lanes]) {
                        *yv = *yv + a * xv;
                    }
                }
            }
        }
    }
}
