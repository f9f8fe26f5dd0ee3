//! The benchmarking thread's CPU time, shared by the benches that report it
//! next to wall time: on a shared machine a thread's wall time counts the
//! time it waits for a core, its CPU time much less.
//!
//! Included with `#[path = "support/cpu.rs"] mod cpu;` (a bench is its own
//! crate); not every bench uses every item.
#![allow(dead_code)]

use std::time::{Duration, Instant};

use criterion::Throughput;
use criterion::measurement::{Measurement, ValueFormatter};

/// CPU time of the calling thread (`clock_gettime(CLOCK_THREAD_CPUTIME_ID)`
/// through `cpu-time`), `None` where the platform does not give it.
pub fn thread_cpu() -> Option<Duration> {
    cpu_time::ThreadTime::try_now()
        .ok()
        .map(|t| t.as_duration())
}

/// Runs `f` `iters` times and returns the thread's CPU time for them (wall
/// time where CPU time is not available): for `iter_custom`.
pub fn cpu_timed(iters: u64, mut f: impl FnMut()) -> Duration {
    let (c0, w0) = (thread_cpu(), Instant::now());
    for _ in 0..iters {
        f();
    }
    match (c0, thread_cpu()) {
        (Some(a), Some(b)) if b >= a => b - a,
        _ => w0.elapsed(),
    }
}

/// A criterion measurement: the benchmarking thread's CPU time in
/// nanoseconds (0 where the platform does not give it).
pub struct ThreadCpu;

impl Measurement for ThreadCpu {
    type Intermediate = Option<Duration>;
    type Value = Duration;

    fn start(&self) -> Self::Intermediate {
        thread_cpu()
    }

    fn end(&self, start: Self::Intermediate) -> Self::Value {
        match (start, thread_cpu()) {
            (Some(a), Some(b)) if b >= a => b - a,
            _ => Duration::ZERO,
        }
    }

    fn add(&self, a: &Self::Value, b: &Self::Value) -> Self::Value {
        *a + *b
    }

    fn zero(&self) -> Self::Value {
        Duration::ZERO
    }

    fn to_f64(&self, v: &Self::Value) -> f64 {
        v.as_nanos() as f64
    }

    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

/// Formats CPU nanoseconds like durations, with a "cpu" mark.
struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, ns: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = if ns < 1e3 {
            (1.0, "ns cpu")
        } else if ns < 1e6 {
            (1e-3, "µs cpu")
        } else if ns < 1e9 {
            (1e-6, "ms cpu")
        } else {
            (1e-9, "s cpu")
        };
        values.iter_mut().for_each(|v| *v *= factor);
        unit
    }

    fn scale_throughputs(
        &self,
        _typical: f64,
        throughput: &Throughput,
        values: &mut [f64],
    ) -> &'static str {
        let n = match *throughput {
            Throughput::Bits(n) | Throughput::Bytes(n) | Throughput::BytesDecimal(n) => n,
            Throughput::Elements(n) | Throughput::ElementsAndBytes { elements: n, .. } => n,
        } as f64;
        values.iter_mut().for_each(|v| *v = n * 1e9 / *v);
        "per cpu second"
    }

    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}
