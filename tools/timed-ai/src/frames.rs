//! Time spent in an AI per game frame, and the report line written at release.

use std::time::Duration;

pub use crate::report_format::{CPU_MARKER, WALL_MARKER as REPORT_MARKER};
use crate::report_format::{INIT_MARKER, LINE_TAG};

/// Accumulates the time of each call into the frame it happened in.
#[derive(Debug, Default)]
pub struct FrameTimes {
    /// The frame being summed (frame 0 until the first UPDATE).
    frame: i32,
    current_ns: u64,
    /// Nanoseconds of every frame before the current one.
    finished_ns: Vec<u64>,
}

impl FrameTimes {
    /// The engine started `frame` (an UPDATE event): the frame before it is complete.
    pub fn start_frame(&mut self, frame: i32) {
        if frame != self.frame {
            self.finished_ns.push(self.current_ns);
            self.frame = frame;
            self.current_ns = 0;
        }
    }

    pub fn add(&mut self, spent: Duration) {
        self.current_ns = self
            .current_ns
            .saturating_add(u64::try_from(spent.as_nanos()).unwrap_or(u64::MAX));
    }

    /// The statistics over all frames, the current one included (at release it is complete).
    pub fn report(&self) -> Report {
        let first_frame = self.frame - self.finished_ns.len() as i32;
        let mut all = self.finished_ns.clone();
        all.push(self.current_ns);
        let (max_index, max_ns) = all
            .iter()
            .copied()
            .enumerate()
            .max_by_key(|&(i, ns)| (ns, std::cmp::Reverse(i)))
            .unwrap_or((0, 0));
        let (later_index, later_max_ns) = all
            .iter()
            .copied()
            .enumerate()
            .skip(1)
            .max_by_key(|&(i, ns)| (ns, std::cmp::Reverse(i)))
            .unwrap_or((0, 0));
        let total_ns: u64 = all.iter().sum();
        let frames = all.len();
        all.sort_unstable();
        let at = |q: f64| all[((frames - 1) as f64 * q).round() as usize];
        Report {
            frames,
            median_ns: at(0.5),
            p99_ns: at(0.99),
            max_ns,
            max_frame: first_frame + max_index as i32,
            later_max_ns,
            later_max_frame: first_frame + later_index as i32,
            total_ns,
        }
    }
}

/// Per-frame statistics of one AI over a game.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Report {
    pub frames: usize,
    pub median_ns: u64,
    pub p99_ns: u64,
    pub max_ns: u64,
    /// The frame that took longest (the first of equals).
    pub max_frame: i32,
    /// The longest frame after the first one (which has the AI's start-up work), and which it was.
    pub later_max_ns: u64,
    pub later_max_frame: i32,
    pub total_ns: u64,
}

impl Report {
    pub fn mean_ns(&self) -> f64 {
        self.total_ns as f64 / self.frames.max(1) as f64
    }

    /// `median .. us, p99 .. us, max .. us (frame F), later max .. us (frame G), mean .. us,
    /// total .. ms over N frames`.
    pub fn figures(&self) -> String {
        let us = |ns: u64| ns as f64 / 1000.0;
        format!(
            "median {:.2} us, p99 {:.2} us, max {:.2} us (frame {}), later max {:.2} us (frame {}), \
             mean {:.2} us, total {:.3} ms over {} frames",
            us(self.median_ns),
            us(self.p99_ns),
            us(self.max_ns),
            self.max_frame,
            us(self.later_max_ns),
            self.later_max_frame,
            self.mean_ns() / 1000.0,
            self.total_ns as f64 / 1e6,
            self.frames,
        )
    }
}

/// The infolog line: wall-clock and thread CPU time per frame, then the init call and the RELEASE
/// event. `braiin cost` (crate braiin-harness, `timed::CostLine`) parses it with the markers of
/// [`crate::report_format`].
pub fn report_line(
    short_name: &str,
    version: &str,
    team: i32,
    wall: &Report,
    cpu: &Report,
    init_call: Duration,
    release_event: Duration,
) -> String {
    format!(
        "{LINE_TAG}{short_name} {version} team {team}: {REPORT_MARKER} {}; {CPU_MARKER} {}; \
         {INIT_MARKER} {:.1} us, release event {:.1} us",
        wall.figures(),
        cpu.figures(),
        init_call.as_secs_f64() * 1e6,
        release_event.as_secs_f64() * 1e6,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calls_are_summed_into_their_frames() {
        let mut times = FrameTimes::default();
        // before the first UPDATE: frame 0 (init, the commander's creation)
        times.add(Duration::from_micros(500));
        times.start_frame(0);
        times.add(Duration::from_micros(10));
        for frame in 1..=100 {
            times.start_frame(frame);
            times.add(Duration::from_micros(frame as u64));
            times.add(Duration::from_micros(1));
        }
        let report = times.report();
        assert_eq!(report.frames, 101);
        assert_eq!(report.max_ns, 510_000);
        assert_eq!(report.max_frame, 0);
        assert_eq!(
            (report.later_max_frame, report.later_max_ns),
            (100, 101_000)
        );
        // frames 1..=100 take 2..=101 us, frame 0 510 us: sorted, index 50 is 52 us
        assert_eq!(report.median_ns, 52_000);
        assert_eq!(report.p99_ns, 101_000);
        assert_eq!(report.total_ns, 510_000 + (2..=101u64).sum::<u64>() * 1000);
    }

    #[test]
    fn the_slowest_frame_is_named() {
        let mut times = FrameTimes::default();
        for frame in 0..10 {
            times.start_frame(frame);
            times.add(Duration::from_micros(if frame == 7 { 90 } else { 3 }));
        }
        let report = times.report();
        assert_eq!((report.max_frame, report.max_ns), (7, 90_000));
        let mut cpu = report;
        cpu.median_ns = 2_500;
        let line = report_line(
            "KAIK",
            "0.13",
            1,
            &report,
            &cpu,
            Duration::from_micros(2),
            Duration::ZERO,
        );
        assert_eq!(
            line,
            "timed-ai KAIK 0.13 team 1: handleEvent time per frame: median 3.00 us, p99 90.00 us, \
             max 90.00 us (frame 7), later max 90.00 us (frame 7), mean 11.70 us, total 0.117 ms over 10 frames; \
             thread CPU time per frame: median 2.50 us, p99 90.00 us, max 90.00 us (frame 7), later max 90.00 us \
             (frame 7), mean 11.70 us, total 0.117 ms over 10 frames; init call 2.0 us, release event 0.0 us"
        );
    }

    #[test]
    fn a_game_without_updates_is_one_frame() {
        let mut times = FrameTimes::default();
        times.add(Duration::from_nanos(1500));
        let report = times.report();
        assert_eq!(report.frames, 1);
        assert_eq!(report.median_ns, 1500);
        assert_eq!(report.max_frame, 0);
    }
}
