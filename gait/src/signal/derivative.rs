//! Finite-difference derivatives on any strictly increasing time grid, with
//! stencil weights from Fornberg's algorithm (Math. Comp. 51, 1988), so uneven
//! steps are handled exactly rather than assumed equal.

/// dx/dt at every sample (unit of `x` per s).
///
/// Three-point stencils: central differences inside, one-sided second-order
/// differences at the two ends. The error is O(h²) everywhere, also on a
/// non-uniform grid. Two samples give their slope at both; fewer give NaN.
/// If `t` and `x` differ in length, or `t` does not strictly increase, the
/// result is NaN (every sample, or where the steps are not positive).
pub fn derivative(t: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if t.len() != n || n < 2 {
        return vec![f64::NAN; n];
    }
    if n == 2 {
        let slope = (x[1] - x[0]) / checked_step(t[0], t[1]);
        return vec![slope; 2];
    }
    (0..n)
        .map(|i| {
            let start = i.saturating_sub(1).min(n - 3);
            apply(t, x, i, start, 3, 1)
        })
        .collect()
}

/// d²x/dt² at every sample (unit of `x` per s²).
///
/// Three-point central stencils inside (O(h²) where the step is uniform, O(h)
/// where it changes) and four-point one-sided O(h²) stencils at the ends
/// (three-point when there are only three samples). Fewer than three samples,
/// a length mismatch or a time that does not strictly increase give NaN.
pub fn second_derivative(t: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if t.len() != n || n < 3 {
        return vec![f64::NAN; n];
    }
    let end_width = if n >= 4 { 4 } else { 3 };
    (0..n)
        .map(|i| {
            if i == 0 {
                apply(t, x, 0, 0, end_width, 2)
            } else if i == n - 1 {
                apply(t, x, i, n - end_width, end_width, 2)
            } else {
                apply(t, x, i, i - 1, 3, 2)
            }
        })
        .collect()
}

/// The `order`-th derivative at `t[at]` from the `width` samples from `start`.
fn apply(t: &[f64], x: &[f64], at: usize, start: usize, width: usize, order: usize) -> f64 {
    let (Some(nodes), Some(values)) = (t.get(start..start + width), x.get(start..start + width))
    else {
        return f64::NAN;
    };
    if !nodes.windows(2).all(|pair| pair[1] > pair[0]) {
        return f64::NAN;
    }
    let Some(&centre) = t.get(at) else {
        return f64::NAN;
    };
    weights(centre, nodes, order)
        .iter()
        .zip(values)
        .map(|(w, v)| w * v)
        .sum()
}

/// The step b − a, NaN unless b > a.
fn checked_step(a: f64, b: f64) -> f64 {
    if b > a {
        b - a
    } else {
        f64::NAN
    }
}

/// The most nodes and the highest order [`weights`] takes: the stencils above.
const MAX_NODES: usize = 4;
const MAX_ORDER: usize = 2;

/// Weights w such that f^(order)(centre) ≈ Σ w\[j\]·f(nodes\[j\]) (Fornberg 1988), one per
/// node (the rest 0), on the stack: this runs at every sample of every marker. NaN for
/// more nodes or a higher order than the stencils above use.
fn weights(centre: f64, nodes: &[f64], order: usize) -> [f64; MAX_NODES] {
    let n = nodes.len();
    if n > MAX_NODES || order > MAX_ORDER {
        return [f64::NAN; MAX_NODES];
    }
    // c[j][k]: weight of node j for the k-th derivative.
    let mut c = [[0.0; MAX_ORDER + 1]; MAX_NODES];
    if n == 0 {
        return [0.0; MAX_NODES];
    }
    c[0][0] = 1.0;
    let mut c1 = 1.0;
    let mut c4 = nodes[0] - centre;
    for i in 1..n {
        let mn = i.min(order);
        let mut c2 = 1.0;
        let c5 = c4;
        c4 = nodes[i] - centre;
        for j in 0..i {
            let c3 = nodes[i] - nodes[j];
            c2 *= c3;
            if j == i - 1 {
                for k in (1..=mn).rev() {
                    c[i][k] = c1 * (k as f64 * c[i - 1][k - 1] - c5 * c[i - 1][k]) / c2;
                }
                c[i][0] = -c1 * c5 * c[i - 1][0] / c2;
            }
            for k in (1..=mn).rev() {
                c[j][k] = (c4 * c[j][k] - k as f64 * c[j][k - 1]) / c3;
            }
            c[j][0] = c4 * c[j][0] / c3;
        }
        c1 = c2;
    }
    c.map(|row| row[order])
}

#[cfg(test)]
mod tests {
    use super::weights;

    #[test]
    fn fornberg_weights_match_the_textbook_stencils() {
        // one weight per node, the fourth 0 for three nodes
        let central = weights(0.0, &[-1.0, 0.0, 1.0], 1);
        assert_eq!(central, [-0.5, 0.0, 0.5, 0.0]);
        let one_sided = weights(0.0, &[0.0, 1.0, 2.0], 1);
        assert_eq!(one_sided, [-1.5, 2.0, -0.5, 0.0]);
        let second = weights(0.0, &[-1.0, 0.0, 1.0], 2);
        assert_eq!(second, [1.0, -2.0, 1.0, 0.0]);
        let four = weights(0.0, &[0.0, 1.0, 2.0, 3.0], 2);
        assert_eq!(four, [2.0, -5.0, 4.0, -1.0]);
        // beyond the stencils the derivatives use: NaN, not an index out of bounds
        assert!(weights(0.0, &[0.0, 1.0, 2.0, 3.0, 4.0], 1)[0].is_nan());
        assert!(weights(0.0, &[0.0, 1.0, 2.0], 3)[0].is_nan());
    }
}
