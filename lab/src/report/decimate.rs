//! Turning long signals into few points without changing what a figure shows: min/max
//! decimation keeps the envelope of chattering signals, zero-order-hold steps for held
//! commands, and one mark per pixel cell for dense scatter plots.

/// Points of y(x), at most ≈ 2·`buckets`: each bucket of consecutive samples is replaced by
/// its minimum and maximum (in time order). Non-finite samples are dropped.
pub fn min_max(xs: &[f64], ys: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let pts = xs
        .iter()
        .zip(ys)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(&x, &y)| (x, y));
    let len = xs.len().min(ys.len());
    let buckets = buckets.max(1);
    if len <= 2 * buckets {
        return pts.collect();
    }
    let all: Vec<(f64, f64)> = pts.collect();
    let size = all.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 1);
    for chunk in all.chunks(size) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}

/// The zero-order-hold staircase of y sampled at xs (y_k held on [x_k, x_{k+1})).
pub fn staircase(xs: &[f64], ys: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut sx = Vec::with_capacity(xs.len() + 16);
    let mut sy = Vec::with_capacity(xs.len() + 16);
    for (k, (&x, &y)) in xs.iter().zip(ys).enumerate() {
        if k > 0 && y != ys[k - 1] {
            sx.push(x);
            sy.push(ys[k - 1]);
        }
        if k == 0 || y != ys[k - 1] || k + 1 == xs.len().min(ys.len()) {
            sx.push(x);
            sy.push(y);
        }
    }
    (sx, sy)
}

/// Inter-event times: at each event t_k (but the last), the gap t_{k+1} − t_k.
pub fn inter_event(events: &[f64]) -> Vec<(f64, f64)> {
    events.windows(2).map(|w| (w[0], w[1] - w[0])).collect()
}

/// The points, keeping one per cell of an `nx`×`ny` grid over the points' bounding box (in
/// input order): a scatter plot that looks the same with far fewer marks.
pub fn one_per_cell(points: &[(f64, f64)], nx: usize, ny: usize) -> Vec<(f64, f64)> {
    let fin = || points.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in fin() {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let cell = |v: f64, lo: f64, hi: f64, n: usize| {
        if hi > lo {
            (((v - lo) / (hi - lo) * n as f64) as usize).min(n - 1)
        } else {
            0
        }
    };
    let (nx, ny) = (nx.max(1), ny.max(1));
    let mut seen = std::collections::HashSet::new();
    fin()
        .filter(|&&(x, y)| seen.insert((cell(x, x0, x1, nx), cell(y, y0, y1, ny))))
        .copied()
        .collect()
}

/// The range [lo, hi] of the y values of all `series`, padded by 5 % (a flat or empty signal
/// gets a unit-wide range around its value).
pub fn padded_range<'a>(series: impl IntoIterator<Item = &'a [(f64, f64)]>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(_, y) in s {
            if y.is_finite() {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(1.0) {
        let half = 0.5 * lo.abs().max(1.0);
        return (lo - half, hi + half);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_max_keeps_the_envelope_and_the_order() {
        let xs: Vec<f64> = (0..1000).map(|k| k as f64).collect();
        let ys: Vec<f64> = xs
            .iter()
            .map(|&x| if x as u64 % 2 == 0 { x } else { -x })
            .collect();
        let p = min_max(&xs, &ys, 10);
        assert!(p.len() <= 20);
        assert!(p.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(p.iter().map(|q| q.1).fold(f64::MIN, f64::max), 998.0);
        assert_eq!(p.iter().map(|q| q.1).fold(f64::MAX, f64::min), -999.0);
        // Short signals pass through, non-finite samples are dropped.
        let p = min_max(&[0.0, 1.0, 2.0], &[1.0, f64::NAN, 3.0], 10);
        assert_eq!(p, vec![(0.0, 1.0), (2.0, 3.0)]);
    }

    #[test]
    fn staircase_holds_each_value_until_the_next_change() {
        let (x, y) = staircase(&[0.0, 1.0, 2.0, 3.0], &[5.0, 5.0, 7.0, 7.0]);
        assert_eq!(x, vec![0.0, 2.0, 2.0, 3.0]);
        assert_eq!(y, vec![5.0, 5.0, 7.0, 7.0]);
    }

    #[test]
    fn inter_event_times() {
        assert_eq!(inter_event(&[0.0, 0.5, 2.0]), vec![(0.0, 0.5), (0.5, 1.5)]);
        assert!(inter_event(&[1.0]).is_empty());
    }

    #[test]
    fn one_mark_per_cell() {
        let mut pts: Vec<(f64, f64)> = (0..1000).map(|k| (k as f64, 1.0)).collect();
        pts.push((0.0, 2.0));
        let d = one_per_cell(&pts, 10, 10);
        assert_eq!(d.len(), 11);
        assert_eq!(d[0], (0.0, 1.0));
        assert!(d.contains(&(0.0, 2.0)));
    }

    #[test]
    fn ranges_are_padded_and_never_empty() {
        let a = [(0.0, -1.0), (1.0, 3.0)];
        assert_eq!(padded_range([&a[..]]), (-1.2, 3.2));
        assert_eq!(padded_range([&[(0.0, 2.0)][..]]), (1.0, 3.0));
        assert_eq!(padded_range(std::iter::empty()), (-1.0, 1.0));
    }
}
