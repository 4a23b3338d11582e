//! The binary's own timing: warm-up, then many samples of many iterations each, and the median
//! of the per-iteration times. (Criterion does the same with more statistics; the binary needs
//! one robust number per workload, quickly, in one process.)

use std::hint::black_box;
use std::time::{Duration, Instant};

/// How long to measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Warm-up before sampling (caches, branch predictors, CPU frequency).
    pub warm_up: Duration,
    /// Target duration of one sample (iterations are batched up to it).
    pub sample: Duration,
    /// Number of samples; the result is their median.
    pub samples: usize,
}

impl Budget {
    /// The full run: 0.3 s warm-up, 31 samples of 20 ms (about a second per workload).
    pub const FULL: Budget = Budget {
        warm_up: Duration::from_millis(300),
        sample: Duration::from_millis(20),
        samples: 31,
    };
    /// `--quick`: 0.1 s warm-up, 15 samples of 10 ms.
    pub const QUICK: Budget = Budget {
        warm_up: Duration::from_millis(100),
        sample: Duration::from_millis(10),
        samples: 15,
    };
}

/// The result of [`measure`]: nanoseconds per iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Median over the samples, ns per iteration.
    pub median_ns: f64,
    /// Fastest sample, ns per iteration.
    pub min_ns: f64,
    /// Slowest sample, ns per iteration.
    pub max_ns: f64,
    /// Iterations per sample.
    pub iters_per_sample: u64,
}

/// Measures `f` (one call = one iteration) under `budget`. The return value of `f` goes
/// through [`black_box`] so the work is not optimised away.
pub fn measure<R, F: FnMut() -> R>(budget: Budget, mut f: F) -> Timing {
    // Warm-up, which also estimates the cost of one call.
    let start = Instant::now();
    let mut calls = 0u64;
    while calls == 0 || start.elapsed() < budget.warm_up {
        black_box(f());
        calls += 1;
    }
    let per_call = start.elapsed().as_secs_f64() / calls as f64;
    let iters = ((budget.sample.as_secs_f64() / per_call.max(1e-9)).ceil() as u64).max(1);
    let mut samples: Vec<f64> = (0..budget.samples.max(1))
        .map(|_| {
            let t = Instant::now();
            for _ in 0..iters {
                black_box(f());
            }
            t.elapsed().as_secs_f64() * 1e9 / iters as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    Timing {
        median_ns: median_sorted(&samples),
        min_ns: samples[0],
        max_ns: samples[samples.len() - 1],
        iters_per_sample: iters,
    }
}

/// Measures several workloads **interleaved**: after each one's warm-up and calibration, the
/// samples are taken round-robin (one sample of each, then the next round), so that load from
/// other processes on a shared machine falls on all of them alike and their ratios stay
/// meaningful. One [`Timing`] per workload, in order.
pub fn measure_interleaved(budget: Budget, work: &mut [&mut dyn FnMut()]) -> Vec<Timing> {
    let mut iters = Vec::with_capacity(work.len());
    for f in work.iter_mut() {
        let start = Instant::now();
        let mut calls = 0u64;
        while calls == 0 || start.elapsed() < budget.warm_up {
            f();
            calls += 1;
        }
        let per_call = start.elapsed().as_secs_f64() / calls as f64;
        iters.push(((budget.sample.as_secs_f64() / per_call.max(1e-9)).ceil() as u64).max(1));
    }
    let mut samples = vec![Vec::with_capacity(budget.samples); work.len()];
    for _ in 0..budget.samples.max(1) {
        for (k, f) in work.iter_mut().enumerate() {
            let t = Instant::now();
            for _ in 0..iters[k] {
                f();
            }
            samples[k].push(t.elapsed().as_secs_f64() * 1e9 / iters[k] as f64);
        }
    }
    samples
        .iter_mut()
        .zip(iters)
        .map(|(s, n)| {
            s.sort_by(f64::total_cmp);
            Timing {
                median_ns: median_sorted(s),
                min_ns: s[0],
                max_ns: s[s.len() - 1],
                iters_per_sample: n,
            }
        })
        .collect()
}

/// The median of a sorted, non-empty slice (mean of the middle two for an even length).
pub fn median_sorted(v: &[f64]) -> f64 {
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaved_measures_each_workload() {
        let (mut a, mut b) = (0u64, 0u64);
        let budget = Budget {
            warm_up: Duration::from_millis(1),
            sample: Duration::from_millis(1),
            samples: 3,
        };
        let t = measure_interleaved(
            budget,
            &mut [&mut || a += 1, &mut || {
                b += 1;
                std::thread::sleep(Duration::from_micros(200));
            }],
        );
        assert_eq!(t.len(), 2);
        // The sleeping workload is the slower one.
        assert!(t[1].median_ns > t[0].median_ns);
        assert!(a >= 3 * t[0].iters_per_sample && b >= 3 * t[1].iters_per_sample);
    }

    #[test]
    fn median_of_odd_and_even() {
        assert_eq!(median_sorted(&[1.0, 2.0, 9.0]), 2.0);
        assert_eq!(median_sorted(&[1.0, 2.0, 4.0, 9.0]), 3.0);
        assert!(median_sorted(&[]).is_nan());
    }

    #[test]
    fn measure_counts_every_iteration() {
        let mut n = 0u64;
        let t = measure(
            Budget {
                warm_up: Duration::from_millis(1),
                sample: Duration::from_millis(1),
                samples: 3,
            },
            || n += 1,
        );
        assert!(t.iters_per_sample >= 1);
        assert!(n >= 3 * t.iters_per_sample);
        assert!(t.min_ns <= t.median_ns && t.median_ns <= t.max_ns);
    }
}
