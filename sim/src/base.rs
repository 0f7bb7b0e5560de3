//! The event-driven base-building simulator of ch. 3 and 4: builders start constructions, time jumps
//! from event to event of the shared [`Economy`], and a finished building changes the economy.
//!
//! Finished buildings of one type are folded into one aggregated activity (their upkeep, conditional
//! output and, for labs, their unit production), so an episode costs a handful of activities whatever
//! the number of buildings.

use crate::economy::{ActivityId, Economy, EconomyActivity, Flows, Res};
use crate::scenario::{Build, Scenario};

/// What one builder is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Job {
    /// Walking to the site of `build`; the construction starts at `until`.
    Travel {
        build: Build,
        until: f64,
    },
    Construct {
        build: Build,
        activity: ActivityId,
    },
}

impl Job {
    pub fn build(&self) -> Build {
        match *self {
            Job::Travel { build, .. } | Job::Construct { build, .. } => build,
        }
    }
}

/// A builder that finished its construction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finished {
    pub builder: usize,
    pub build: Build,
    /// When its action started (travel included).
    pub started: f64,
}

/// Why an episode cannot go on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Stuck {
    #[error("no builder is working")]
    Idle,
    #[error("the economy can never pay for the running constructions")]
    Starved,
}

/// The event-driven base-building world.
#[derive(Clone, Debug)]
pub struct BaseSim<'s> {
    scenario: &'s Scenario,
    pub economy: Economy,
    /// Finished buildings, by [`Build::index`].
    pub built: [u32; 3],
    /// One aggregated activity per building type (upkeep, output, production), once one is finished.
    running: [Option<ActivityId>; 3],
    jobs: Vec<Option<Job>>,
    started: Vec<f64>,
    done: Vec<ActivityId>,
    flows: Flows,
}

impl<'s> BaseSim<'s> {
    pub fn new(scenario: &'s Scenario) -> Self {
        Self::with_builders(scenario, scenario.builders)
    }

    pub fn with_builders(scenario: &'s Scenario, builders: usize) -> Self {
        BaseSim {
            scenario,
            economy: scenario.start_economy(),
            built: [0; 3],
            running: [None; 3],
            jobs: vec![None; builders],
            started: vec![0.0; builders],
            done: Vec::with_capacity(8),
            flows: Flows::default(),
        }
    }

    /// Back to the start of the scenario, keeping the allocations.
    pub fn reset(&mut self) {
        self.economy = self.scenario.start_economy();
        self.built = [0; 3];
        self.running = [None; 3];
        self.jobs.iter_mut().for_each(|j| *j = None);
        self.started.iter_mut().for_each(|t| *t = 0.0);
    }

    /// A world with `built` buildings already finished and the given stock, at time 0, no builder
    /// working (the dynamic-programming search restarts from such states).
    pub fn from_counts(
        scenario: &'s Scenario,
        builders: usize,
        built: [u32; 3],
        stock: Res,
    ) -> Self {
        let mut sim = Self::with_builders(scenario, builders);
        for b in Build::ALL {
            for _ in 0..built[b.index()] {
                sim.finish_building(b);
            }
        }
        sim.economy.metal.current = stock.metal.min(sim.economy.metal.storage);
        sim.economy.energy.current = stock.energy.min(sim.economy.energy.storage);
        sim
    }

    pub fn scenario(&self) -> &'s Scenario {
        self.scenario
    }

    pub fn time(&self) -> f64 {
        self.economy.time
    }

    pub fn builders(&self) -> usize {
        self.jobs.len()
    }

    pub fn job(&self, builder: usize) -> Option<Job> {
        self.jobs[builder]
    }

    pub fn labs(&self) -> u32 {
        self.built[Build::Lab.index()]
    }

    /// How far builder's action is, in [0, 1] (travel counts as 0).
    pub fn progress(&self, builder: usize) -> f64 {
        match self.jobs[builder] {
            Some(Job::Construct { activity, .. }) => {
                self.economy.activity(activity).map_or(0.0, |a| a.progress)
            }
            _ => 0.0,
        }
    }

    /// Builder starts building `build` now.
    pub fn start(&mut self, builder: usize, build: Build) {
        debug_assert!(self.jobs[builder].is_none(), "builder {builder} is busy");
        let now = self.economy.time;
        self.started[builder] = now;
        self.jobs[builder] = Some(if self.scenario.travel_time > 0.0 {
            Job::Travel {
                build,
                until: now + self.scenario.travel_time,
            }
        } else {
            Job::Construct {
                build,
                activity: self.economy.add_activity(self.scenario.construction(build)),
            }
        });
    }

    /// Stock and gain (income − usage) now.
    pub fn stock_and_gain(&mut self) -> (Res, Res) {
        self.economy.flows_into(&mut self.flows);
        (self.economy.current(), self.flows.net())
    }

    /// Jump to the moment the next construction finishes; every construction finishing at that instant
    /// is reported in `out` (builder order) and its building takes effect.
    pub fn run_to_completion(&mut self, out: &mut Vec<Finished>) -> Result<(), Stuck> {
        out.clear();
        if self.jobs.iter().all(Option::is_none) {
            return Err(Stuck::Idle);
        }
        while out.is_empty() {
            self.step_once(f64::INFINITY, out)?;
        }
        Ok(())
    }

    /// Move `dt` seconds forward (a frame of a frame-stepped loop), exactly: constructions finishing
    /// inside it are reported in `out` and take effect at their own instant; their builders stay
    /// idle until the caller starts something new.
    pub fn advance(&mut self, dt: f64, out: &mut Vec<Finished>) {
        out.clear();
        let end = self.economy.time + dt;
        while self.economy.time < end - 1e-12 {
            if self.step_once(end, out).is_err() {
                break;
            }
        }
    }

    /// One event (of the economy or a builder's travel), or up to `limit` if none comes first.
    fn step_once(&mut self, limit: f64, out: &mut Vec<Finished>) -> Result<(), Stuck> {
        // Travel ends are the builders' own events; the economy does not know them.
        let now = self.economy.time;
        let travel_end = self
            .jobs
            .iter()
            .filter_map(|j| match j {
                Some(Job::Travel { until, .. }) => Some(*until),
                _ => None,
            })
            .fold(f64::INFINITY, f64::min);
        self.done.clear();
        let jumped = self
            .economy
            .advance_to_next_event(travel_end.min(limit) - now, &mut self.done);
        if !jumped.is_finite() {
            return Err(Stuck::Starved);
        }
        if self.economy.time >= travel_end - 1e-12 {
            for b in 0..self.jobs.len() {
                if let Some(Job::Travel { build, until }) = self.jobs[b] {
                    if until <= self.economy.time + 1e-12 {
                        let activity = self.economy.add_activity(self.scenario.construction(build));
                        self.jobs[b] = Some(Job::Construct { build, activity });
                    }
                }
            }
        }
        if self.done.is_empty() {
            return Ok(());
        }
        let busy = self
            .jobs
            .iter()
            .filter(|j| matches!(j, Some(Job::Construct { .. })))
            .count();
        if busy > self.done.len() {
            self.finish_twins();
        }
        let first = out.len();
        for b in 0..self.jobs.len() {
            if let Some(Job::Construct { build, activity }) = self.jobs[b] {
                if self.done.contains(&activity) {
                    self.economy.remove_activity(activity);
                    self.jobs[b] = None;
                    out.push(Finished {
                        builder: b,
                        build,
                        started: self.started[b],
                    });
                }
            }
        }
        let builds: Vec<Build> = out[first..].iter().map(|f| f.build).collect();
        for b in builds {
            self.finish_building(b);
        }
        Ok(())
    }

    /// Identical constructions started together finish together; float rounding may leave a twin
    /// a hair short (or exactly done without its own event), so finish everything within a
    /// nanosecond of now.
    fn finish_twins(&mut self) {
        for job in &self.jobs {
            let Some(Job::Construct { activity, .. }) = job else {
                continue;
            };
            if self.done.contains(activity) {
                continue;
            }
            // Within 1e-10 of done: at most a few nanoseconds of work at any build rate.
            if self
                .economy
                .activity(*activity)
                .is_some_and(|a| a.is_done() || a.progress > 1.0 - 1e-10)
            {
                self.done.push(*activity);
            }
        }
    }

    /// A single builder's whole action: start `build`, run until it is finished. Returns its duration.
    pub fn build_now(
        &mut self,
        builder: usize,
        build: Build,
        out: &mut Vec<Finished>,
    ) -> Result<f64, Stuck> {
        let t0 = self.economy.time;
        self.start(builder, build);
        loop {
            self.run_to_completion(out)?;
            if out.iter().any(|f| f.builder == builder) {
                return Ok(self.economy.time - t0);
            }
        }
    }

    /// A building of type `b` takes effect: unconditional output, storage, and its share of the
    /// aggregated upkeep/output/production activity.
    fn finish_building(&mut self, b: Build) {
        let sc = self.scenario;
        let spec = sc.building(b);
        self.built[b.index()] += 1;
        let n = self.built[b.index()];
        self.economy
            .add_income(Res::new(spec.metal_make, spec.energy_make));
        self.economy
            .add_storage(Res::new(spec.metal_storage, spec.energy_storage));
        let mut demand = Res::new(spec.metal_upkeep, spec.energy_upkeep);
        if b == Build::Lab && sc.labs_produce {
            demand += sc.lab_production().demand;
        }
        let output = Res::new(spec.metal_extract, 0.0);
        if demand == Res::ZERO && output == Res::ZERO {
            return;
        }
        let all = EconomyActivity::upkeep(demand.scale(n as f64), output.scale(n as f64), n);
        match self.running[b.index()] {
            Some(id) => {
                if let Some(a) = self.economy.activity_mut(id) {
                    *a = all;
                }
            }
            None => self.running[b.index()] = Some(self.economy.add_activity(all)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Builder 0's first action in `sc`, building `build`: its answer, and the simulation after it.
    fn first_build(sc: &Scenario, build: Build) -> (Result<f64, Stuck>, BaseSim<'_>) {
        let mut sim = BaseSim::new(sc);
        let answer = sim.build_now(0, build, &mut Vec::new());
        (answer, sim)
    }

    #[test]
    fn one_builder_lab_takes_buildtime_over_workertime_when_paid() {
        let sc = Scenario::ch3();
        let (t, sim) = first_build(&sc, Build::Lab);
        let t = t.unwrap();
        // 6500 / 80 s; 1000 M covers 650, 1000 E + 25 E/s covers 1200.
        assert!((t - 81.25).abs() < 1e-9, "{t}");
        assert_eq!(sim.labs(), 1);
        assert!((sim.economy.metal.current - (1000.0 - 650.0 + 1.5 * 81.25)).abs() < 1e-6);
    }

    #[test]
    fn finished_extractor_adds_metal_and_draws_energy() {
        let sc = Scenario::ch3();
        let (answer, sim) = first_build(&sc, Build::MetalExtractor);
        answer.unwrap();
        let f = sim.economy.flows();
        assert!((f.income.metal - 3.5).abs() < 1e-12);
        assert!((f.usage.energy - 3.0).abs() < 1e-12);
    }

    #[test]
    fn twins_finish_together() {
        let sc = Scenario::ch4(3);
        let mut sim = BaseSim::new(&sc);
        for b in 0..3 {
            sim.start(b, Build::Solar);
        }
        let mut out = Vec::new();
        sim.run_to_completion(&mut out).unwrap();
        assert_eq!(out.len(), 3);
        assert_eq!(sim.built[Build::Solar.index()], 3);
    }

    #[test]
    fn travel_delays_the_start() {
        let sc = Scenario {
            travel_time: 10.0,
            ..Scenario::ch3()
        };
        let t = first_build(&sc, Build::Lab).0.unwrap();
        assert!((t - 91.25).abs() < 1e-9, "{t}");
    }

    #[test]
    fn starving_is_an_error_not_a_hang() {
        let sc = Scenario {
            start_metal: 0.0,
            metal_income: 0.0,
            ..Scenario::ch3()
        };
        assert_eq!(first_build(&sc, Build::Lab).0, Err(Stuck::Starved));
    }
}
