//! Gaussian smoothing of a grid, separable (rows, then columns), the kernel truncated at 4σ
//! and renormalized where it meets the grid's edge (so a constant stays constant).

/// Smooths `heights` (`nx × ny`, row-major) with a Gaussian of standard deviation `sigma`
/// (m) on a grid of node spacing `spacing` (m). `sigma = 0` leaves it unchanged.
pub fn gaussian(heights: &mut [f64], nx: usize, ny: usize, spacing: [f64; 2], sigma: f64) {
    if sigma <= 0.0 {
        return;
    }
    let kernel = |d: f64| -> Vec<f64> {
        let s = sigma / d;
        let half = (4.0 * s).ceil() as usize;
        (0..=2 * half)
            .map(|k| (-0.5 * ((k as f64 - half as f64) / s).powi(2)).exp())
            .collect()
    };
    let line = |data: &[f64], out: &mut [f64], k: &[f64]| {
        let n = data.len();
        let half = k.len() / 2;
        for (i, o) in out.iter_mut().enumerate() {
            let lo = i.saturating_sub(half);
            let hi = (i + half).min(n - 1);
            let (mut sum, mut w) = (0.0, 0.0);
            for (m, &v) in data.iter().enumerate().take(hi + 1).skip(lo) {
                let kw = k[m + half - i];
                sum += kw * v;
                w += kw;
            }
            *o = sum / w;
        }
    };
    let kx = kernel(spacing[0]);
    let mut buf = vec![0.0; nx.max(ny)];
    for row in heights.chunks_exact_mut(nx) {
        line(row, &mut buf[..nx], &kx);
        row.copy_from_slice(&buf[..nx]);
    }
    let ky = kernel(spacing[1]);
    let mut column = vec![0.0; ny];
    for i in 0..nx {
        for (j, c) in column.iter_mut().enumerate() {
            *c = heights[j * nx + i];
        }
        line(&column, &mut buf[..ny], &ky);
        for j in 0..ny {
            heights[j * nx + i] = buf[j];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_stays_constant_and_a_spike_spreads_as_a_gaussian() {
        // The spike sits more than two kernel half-widths (2 × 8 nodes) from every edge, so
        // no output it reaches has a truncated, renormalised window and the mass is kept.
        let (nx, ny) = (41, 41);
        let mut flat = vec![2.5; nx * ny];
        gaussian(&mut flat, nx, ny, [1.0, 1.0], 3.0);
        assert!(flat.iter().all(|h| (h - 2.5).abs() < 1e-12));
        let mut spike = vec![0.0; nx * ny];
        spike[20 * nx + 20] = 1.0;
        gaussian(&mut spike, nx, ny, [0.5, 0.5], 1.0);
        // σ = 1 m = 2 nodes: the peak is 1/(2π·2²) of the mass, total mass 1.
        let total: f64 = spike.iter().sum();
        assert!((total - 1.0).abs() < 1e-9);
        let peak = spike[20 * nx + 20];
        assert!(
            (peak - 1.0 / (2.0 * std::f64::consts::PI * 4.0)).abs() < 1e-3,
            "{peak}"
        );
    }
}
