//! The figures of the paper's Table 1: mean g and mean |e_x|, |e_y|, |e_z| over a run, over
//! all ticks and after a settling window, plus evaluations per tick.

use crate::record::TickRecord;

/// Means over a set of ticks.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorStats {
    /// Ticks averaged.
    pub ticks: usize,
    /// Mean position error g = ‖e‖ (the paper's objective), metres.
    pub mean_position_error: f64,
    /// Mean |e_x|, |e_y|, |e_z|, metres.
    pub mean_abs_error: [f64; 3],
    /// Largest g, metres.
    pub max_position_error: f64,
    /// Root-mean-square of g, metres.
    pub rms_position_error: f64,
}

/// Table 1 figures of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingMetrics {
    /// Over every tick.
    pub all: ErrorStats,
    /// Over ticks at or after the settling time.
    pub settled: ErrorStats,
    /// The settling time used, seconds.
    pub settle_time: f64,
    /// Mean objective evaluations per tick.
    pub evaluations_per_tick: f64,
    /// Largest evaluations in one tick.
    pub max_evaluations: u32,
}

#[derive(Clone, Copy, Debug, Default)]
struct Sums {
    ticks: usize,
    g: f64,
    g2: f64,
    e: [f64; 3],
    g_max: f64,
}

impl Sums {
    fn add(&mut self, g: f64, e: [f64; 3]) {
        self.ticks += 1;
        self.g += g;
        self.g2 += g * g;
        for (s, v) in self.e.iter_mut().zip(e) {
            *s += v.abs();
        }
        self.g_max = self.g_max.max(g);
    }

    fn stats(&self) -> ErrorStats {
        if self.ticks == 0 {
            return ErrorStats::default();
        }
        let n = self.ticks as f64;
        ErrorStats {
            ticks: self.ticks,
            mean_position_error: self.g / n,
            mean_abs_error: self.e.map(|v| v / n),
            max_position_error: self.g_max,
            rms_position_error: libm::sqrt(self.g2 / n),
        }
    }
}

/// Accumulates [`TrackingMetrics`] tick by tick, in constant memory.
#[derive(Clone, Copy, Debug, Default)]
pub struct MetricsAccumulator {
    settle_time: f64,
    all: Sums,
    settled: Sums,
    evaluations: u64,
    max_evaluations: u32,
}

impl MetricsAccumulator {
    /// Ticks at `t >= settle_time` (seconds) also count towards the settled figures.
    pub fn new(settle_time: f64) -> Self {
        Self {
            settle_time,
            ..Self::default()
        }
    }

    /// Adds one tick.
    pub fn push<const N: usize>(&mut self, record: &TickRecord<N>) {
        let e = [record.error.x, record.error.y, record.error.z];
        self.all.add(record.position_error, e);
        if record.t >= self.settle_time - 1e-9 {
            self.settled.add(record.position_error, e);
        }
        self.evaluations += u64::from(record.evaluations);
        self.max_evaluations = self.max_evaluations.max(record.evaluations);
    }

    /// The figures so far.
    pub fn finish(&self) -> TrackingMetrics {
        TrackingMetrics {
            all: self.all.stats(),
            settled: self.settled.stats(),
            settle_time: self.settle_time,
            evaluations_per_tick: if self.all.ticks == 0 {
                0.0
            } else {
                self.evaluations as f64 / self.all.ticks as f64
            },
            max_evaluations: self.max_evaluations,
        }
    }
}
