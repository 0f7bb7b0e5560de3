//! The team economy of a TA-like game (Balanced Annihilation), shared by both ways the simulator steps.
//!
//! Metal and energy each have a stock (`current`, capped by `storage`). Everything that makes or draws
//! resources does so continuously, at rates per game second:
//!
//! - unconditional income (the commander's 1.5 M/s and 25 E/s, solar collectors' +20 E/s),
//! - [`EconomyActivity`]s: anything that draws resources while it runs, optionally makes resources in
//!   proportion (a metal extractor drawing energy upkeep), and optionally makes progress towards a
//!   completion (a construction; a lab producing units, which repeats).
//!
//! When a stock is empty and the demand on it exceeds its income, every consumer of that resource is
//! slowed by the same shortage ratio `income / demand` (as BA/Spring slow construction when the team
//! cannot pay); a consumer of both resources runs at the smaller of the two ratios, and a metal extractor
//! short of energy makes proportionally less metal.
//!
//! Between events all rates are constant, so the state moves linearly. Events are: an activity
//! completing (or a production round finishing), and a stock becoming empty or full. [`Economy::advance`]
//! walks from event to event inside any `dt`, so a 30 Hz frame loop and an event-driven jump
//! ([`Economy::next_event`] then `advance`) compute the same trajectory.

use braiin_ai::game::{Resource, ResourceState};
use serde::{Deserialize, Serialize};

/// An amount or a rate of both resources.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Res {
    pub metal: f64,
    pub energy: f64,
}

impl Res {
    pub const ZERO: Res = Res {
        metal: 0.0,
        energy: 0.0,
    };

    pub const fn new(metal: f64, energy: f64) -> Self {
        Res { metal, energy }
    }

    pub fn get(self, resource: Resource) -> f64 {
        match resource {
            Resource::Metal => self.metal,
            Resource::Energy => self.energy,
        }
    }

    pub fn scale(self, k: f64) -> Res {
        Res::new(self.metal * k, self.energy * k)
    }
}

impl std::ops::Add for Res {
    type Output = Res;
    fn add(self, o: Res) -> Res {
        Res::new(self.metal + o.metal, self.energy + o.energy)
    }
}

impl std::ops::AddAssign for Res {
    fn add_assign(&mut self, o: Res) {
        *self = *self + o;
    }
}

impl std::ops::Sub for Res {
    type Output = Res;
    fn sub(self, o: Res) -> Res {
        Res::new(self.metal - o.metal, self.energy - o.energy)
    }
}

/// Something that draws resources continuously while it runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EconomyActivity {
    /// Resources drawn per second at full speed (already multiplied by `count`).
    pub demand: Res,
    /// Resources made per second at full speed (already multiplied by `count`), scaled by the speed the
    /// activity actually runs at (a metal extractor's metal).
    pub output: Res,
    /// Progress per second at full speed, in completions per second (construction: workertime /
    /// buildtime); 0 for activities that never complete (upkeep).
    pub work_rate: f64,
    /// Progress of the current round in [0, 1].
    pub progress: f64,
    /// Production: on completion progress starts again at 0 and `completed` counts the rounds.
    /// Construction (`false`): on completion the activity stops drawing and waits to be removed.
    pub repeat: bool,
    /// Rounds completed so far.
    pub completed: u64,
    /// How many identical units this activity stands for (demand, output and work are for all of them).
    pub count: u32,
    /// An energy converter run by the game's rules: it draws only energy above the economy's
    /// [`Economy::conversion_floor`] (the rest of the time it idles).
    #[serde(default)]
    pub spare_energy_only: bool,
}

/// How fast an activity runs under the given shortage ratios.
fn speed_at(a: &EconomyActivity, ratio: Res) -> f64 {
    if a.is_done() {
        return 0.0;
    }
    let mut f: f64 = 1.0;
    if a.uses(Resource::Metal) {
        f = f.min(ratio.metal);
    }
    if a.uses(Resource::Energy) {
        f = f.min(ratio.energy);
    }
    f
}

/// A running activity's rates, for the shortage solver.
#[derive(Clone, Copy, Debug, Default)]
struct Row {
    demand: Res,
    output: Res,
}

impl Row {
    fn speed(&self, ratio: Res) -> f64 {
        let mut f: f64 = 1.0;
        if self.demand.metal > 0.0 {
            f = f.min(ratio.metal);
        }
        if self.demand.energy > 0.0 {
            f = f.min(ratio.energy);
        }
        f
    }
}

/// The shortage ratios of the empty resources (`empty`: metal, energy). Each empty resource's ratio is
/// the largest at which its consumers' draw (each also capped by the other resource's ratio if it
/// uses both) can be paid from income, so the stock stays at exactly 0 until the next event. The two
/// depend on each other (an extractor's metal needs energy), so they are solved in turn until they
/// settle.
fn shortage_ratios(rows: &[Row], base: Res, empty: (bool, bool)) -> Res {
    let mut ratio = Res::new(1.0, 1.0);
    for _ in 0..8 {
        let prev = ratio;
        if empty.1 {
            ratio.energy = solve_ratio(rows, base, Resource::Energy, ratio);
        }
        if empty.0 {
            ratio.metal = solve_ratio(rows, base, Resource::Metal, ratio);
        }
        // With one empty resource and no activity making what it uses, one pass is exact.
        let settled =
            (ratio.metal - prev.metal).abs() < 1e-12 && (ratio.energy - prev.energy).abs() < 1e-12;
        let self_fed = rows.iter().any(|r| {
            (empty.0 && r.output.metal > 0.0 && r.demand.metal > 0.0)
                || (empty.1 && r.output.energy > 0.0 && r.demand.energy > 0.0)
        });
        let simple = empty.0 != empty.1 && !self_fed;
        if settled || simple {
            break;
        }
    }
    ratio
}

/// The shortage ratio of empty resource `r` given the current ratios of both.
fn solve_ratio(rows: &[Row], base: Res, r: Resource, ratio: Res) -> f64 {
    let other = match r {
        Resource::Metal => Resource::Energy,
        Resource::Energy => Resource::Metal,
    };
    let cap = |row: &Row| {
        if row.demand.get(other) > 0.0 {
            ratio.get(other)
        } else {
            1.0
        }
    };
    let mut income = base.get(r);
    let (mut full, mut total) = (0.0, 0.0);
    for row in rows {
        income += row.output.get(r) * row.speed(ratio);
        let d = row.demand.get(r);
        if d > 0.0 {
            full += d * cap(row);
            total += d;
        }
    }
    if full <= income {
        return 1.0;
    }
    // f(rho) = sum of demand * min(rho, cap) is increasing, piecewise linear and at most rho * total,
    // so its root is at least income / total. Starting there, each step fixes the consumers already
    // held back by their cap; that set only grows, and once it stops changing the step repeats.
    let mut rho = (income / total).clamp(0.0, 1.0);
    for _ in 0..=rows.len() {
        let (mut fixed, mut free) = (0.0, 0.0);
        for row in rows.iter().filter(|row| row.demand.get(r) > 0.0) {
            let c = cap(row);
            let d = row.demand.get(r);
            if c < rho {
                fixed += d * c;
            } else {
                free += d;
            }
        }
        let next = if free > 0.0 {
            ((income - fixed) / free).clamp(0.0, 1.0)
        } else {
            1.0
        };
        if (next - rho).abs() <= 1e-15 {
            return next;
        }
        rho = next;
    }
    rho
}

impl EconomyActivity {
    /// A construction of a unit costing `cost` with `build_time` work units, by builders with
    /// `worker_time` build power in total: draws cost × workertime / buildtime per second.
    pub fn construction(cost: Res, build_time: f64, worker_time: f64) -> Self {
        let rate = worker_time / build_time;
        EconomyActivity {
            demand: cost.scale(rate),
            output: Res::ZERO,
            work_rate: rate,
            progress: 0.0,
            repeat: false,
            completed: 0,
            count: 1,
            spare_energy_only: false,
        }
    }

    /// A factory producing one unit type over and over (its upkeep is what a lab costs the economy).
    pub fn production(unit_cost: Res, unit_build_time: f64, factory_worker_time: f64) -> Self {
        EconomyActivity {
            repeat: true,
            ..EconomyActivity::construction(unit_cost, unit_build_time, factory_worker_time)
        }
    }

    /// `count` buildings with a constant upkeep and output (metal extractors with energy upkeep).
    pub fn upkeep(demand: Res, output: Res, count: u32) -> Self {
        EconomyActivity {
            demand,
            output,
            work_rate: 0.0,
            progress: 0.0,
            repeat: false,
            completed: 0,
            count,
            spare_energy_only: false,
        }
    }

    /// `count` energy converters turning up to `demand` energy a second into `output` metal, only
    /// from energy above the economy's [`Economy::conversion_floor`].
    pub fn conversion(demand: Res, output: Res, count: u32) -> Self {
        EconomyActivity {
            spare_energy_only: true,
            ..EconomyActivity::upkeep(demand, output, count)
        }
    }

    /// A construction that reached completion and now waits for its owner to remove it.
    pub fn is_done(&self) -> bool {
        !self.repeat && self.work_rate > 0.0 && self.progress >= 1.0
    }

    fn uses(&self, r: Resource) -> bool {
        !self.is_done() && self.demand.get(r) > 0.0
    }
}

/// Handle of an activity in an [`Economy`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ActivityId(pub u32);

/// One resource's stock.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stock {
    pub current: f64,
    pub storage: f64,
}

/// The rates in force until the next event.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flows {
    /// Made per second (unconditional income plus activities' output at their speed).
    pub income: Res,
    /// Drawn per second by the activities at their speed.
    pub usage: Res,
    /// Shortage ratio per resource in (0, 1]: 1 unless the stock is empty and demand exceeds income.
    pub ratio: Res,
    /// Speed factor of each activity (same order as [`Economy::activities`]).
    pub speed: Vec<f64>,
}

impl Flows {
    /// Income minus usage (the change of an unconstrained stock).
    pub fn net(&self) -> Res {
        self.income - self.usage
    }
}

/// What happens at the next event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// An activity finishes a round (a construction completes, a lab finishes a unit).
    Completion(ActivityId),
    /// A stock runs empty (shortage starts).
    Empty(Resource),
    /// A stock fills up (income beyond storage is lost from here on).
    Full(Resource),
    /// The energy stock reaches the converters' floor, from above or below.
    ConversionFloor,
}

/// Stock values closer than this to 0 or to storage are snapped to it (avoids events a few ulps away).
const EPS: f64 = 1e-9;

/// A team's economy. Cheap to clone (a handful of activities).
#[derive(Clone, Debug, PartialEq)]
pub struct Economy {
    pub metal: Stock,
    pub energy: Stock,
    /// Unconditional income per second.
    pub income: Res,
    /// Game seconds since start.
    pub time: f64,
    ids: Vec<ActivityId>,
    activities: Vec<EconomyActivity>,
    next_id: u32,
    /// Resources lost because a stock was full (for diagnostics and tests).
    pub wasted: Res,
    /// Share of the energy storage that converters leave alone (0: they draw like any upkeep).
    /// Balanced Annihilation's rules convert only what is above 75%.
    pub conversion_floor: f64,
    /// Reused buffer of the stepping functions.
    scratch: Flows,
}

impl Economy {
    /// A new economy with `start` resources in stock, `storage` capacity and unconditional `income`.
    pub fn new(start: Res, storage: Res, income: Res) -> Self {
        Economy {
            metal: Stock {
                current: start.metal.min(storage.metal),
                storage: storage.metal,
            },
            energy: Stock {
                current: start.energy.min(storage.energy),
                storage: storage.energy,
            },
            income,
            time: 0.0,
            ids: Vec::new(),
            activities: Vec::new(),
            next_id: 0,
            wasted: Res::ZERO,
            conversion_floor: 0.0,
            scratch: Flows::default(),
        }
    }

    /// The same economy with converters leaving `share` of the energy storage alone.
    pub fn with_conversion_floor(self, share: f64) -> Self {
        Economy {
            conversion_floor: share.clamp(0.0, 1.0),
            ..self
        }
    }

    pub fn stock(&self, r: Resource) -> &Stock {
        match r {
            Resource::Metal => &self.metal,
            Resource::Energy => &self.energy,
        }
    }

    fn stock_mut(&mut self, r: Resource) -> &mut Stock {
        match r {
            Resource::Metal => &mut self.metal,
            Resource::Energy => &mut self.energy,
        }
    }

    /// Current stock of both resources.
    pub fn current(&self) -> Res {
        Res::new(self.metal.current, self.energy.current)
    }

    /// Storage capacity of both resources.
    pub fn storage(&self) -> Res {
        Res::new(self.metal.storage, self.energy.storage)
    }

    /// Add unconditional income (a finished solar collector: `Res::new(0.0, 20.0)`).
    pub fn add_income(&mut self, r: Res) {
        self.income += r;
    }

    /// Add storage capacity (negative to remove; the stock is capped to the new capacity).
    pub fn add_storage(&mut self, r: Res) {
        self.metal.storage = (self.metal.storage + r.metal).max(0.0);
        self.energy.storage = (self.energy.storage + r.energy).max(0.0);
        self.metal.current = self.metal.current.min(self.metal.storage);
        self.energy.current = self.energy.current.min(self.energy.storage);
    }

    pub fn add_activity(&mut self, a: EconomyActivity) -> ActivityId {
        let id = ActivityId(self.next_id);
        self.next_id += 1;
        self.ids.push(id);
        self.activities.push(a);
        id
    }

    pub fn remove_activity(&mut self, id: ActivityId) -> Option<EconomyActivity> {
        let i = self.ids.iter().position(|&x| x == id)?;
        self.ids.swap_remove(i);
        Some(self.activities.swap_remove(i))
    }

    pub fn activity(&self, id: ActivityId) -> Option<&EconomyActivity> {
        self.ids
            .iter()
            .position(|&x| x == id)
            .map(|i| &self.activities[i])
    }

    pub fn activity_mut(&mut self, id: ActivityId) -> Option<&mut EconomyActivity> {
        self.ids
            .iter()
            .position(|&x| x == id)
            .map(move |i| &mut self.activities[i])
    }

    /// All activities with their ids.
    pub fn activities(&self) -> impl Iterator<Item = (ActivityId, &EconomyActivity)> {
        self.ids.iter().copied().zip(self.activities.iter())
    }

    /// The rates in force now (constant until the next event).
    pub fn flows(&self) -> Flows {
        let mut f = Flows::default();
        self.flows_into(&mut f);
        f
    }

    /// [`Economy::flows`] into a reused buffer.
    pub fn flows_into(&self, out: &mut Flows) {
        // Converters on spare energy take no part in a shortage: they only run above the floor.
        let on_spare = |a: &EconomyActivity| self.conversion_floor > 0.0 && a.spare_energy_only;
        let mut ratio = Res::new(1.0, 1.0);
        let empty = (self.metal.current <= 0.0, self.energy.current <= 0.0);
        if empty.0 || empty.1 {
            // The running activities' rates, gathered once (on the stack for the usual handful).
            let rows = self
                .activities
                .iter()
                .filter(|a| !a.is_done() && !on_spare(a))
                .map(|a| Row {
                    demand: a.demand,
                    output: a.output,
                });
            let mut buf = [Row::default(); 32];
            let mut k = 0;
            for r in rows.clone() {
                if k == buf.len() {
                    break;
                }
                buf[k] = r;
                k += 1;
            }
            ratio = if k < buf.len() {
                shortage_ratios(&buf[..k], self.income, empty)
            } else {
                shortage_ratios(&rows.collect::<Vec<_>>(), self.income, empty)
            };
        }
        out.speed.clear();
        let mut income = self.income;
        let mut usage = Res::ZERO;
        let mut converting = Res::ZERO;
        for a in &self.activities {
            let s = speed_at(a, ratio);
            out.speed.push(s);
            if on_spare(a) {
                converting += a.demand.scale(s);
                continue;
            }
            income += a.output.scale(s);
            usage += a.demand.scale(s);
        }
        // Converters run at full speed above the floor, not at all below it, and at the floor on
        // what is spare: the energy stock then stays there.
        let conversion = if converting.energy <= 0.0 {
            1.0
        } else {
            let floor = self.conversion_floor * self.energy.storage;
            if self.energy.current > floor + EPS {
                1.0
            } else if self.energy.current >= floor - EPS {
                ((income.energy - usage.energy) / converting.energy).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        for (a, s) in self.activities.iter().zip(out.speed.iter_mut()) {
            if on_spare(a) {
                *s *= conversion;
                income += a.output.scale(*s);
                usage += a.demand.scale(*s);
            }
        }
        out.income = income;
        out.usage = usage;
        out.ratio = ratio;
    }

    /// Time from now to the next event and what it is; `None` if nothing will ever change.
    pub fn next_event(&self) -> Option<(f64, EventKind)> {
        self.next_event_with(&self.flows())
    }

    /// [`Economy::next_event`] with flows already computed.
    pub fn next_event_with(&self, flows: &Flows) -> Option<(f64, EventKind)> {
        let mut best: Option<(f64, EventKind)> = None;
        let mut consider = |t: f64, k: EventKind| {
            if t.is_finite() && best.map_or(true, |(b, _)| t < b) {
                best = Some((t.max(0.0), k));
            }
        };
        for (i, a) in self.activities.iter().enumerate() {
            let rate = a.work_rate * flows.speed[i];
            if rate > 0.0 && !a.is_done() {
                consider(
                    (1.0 - a.progress) / rate,
                    EventKind::Completion(self.ids[i]),
                );
            }
        }
        let net = flows.net();
        if self.conversion_floor > 0.0 && self.activities.iter().any(|a| a.spare_energy_only) {
            let floor = self.conversion_floor * self.energy.storage;
            let (current, n) = (self.energy.current, net.energy);
            if (n < 0.0 && current > floor + EPS) || (n > 0.0 && current < floor - EPS) {
                consider((floor - current) / n, EventKind::ConversionFloor);
            }
        }
        for r in Resource::ALL {
            let s = self.stock(r);
            let n = net.get(r);
            if n < 0.0 && s.current > 0.0 {
                consider(s.current / -n, EventKind::Empty(r));
            } else if n > 0.0 && s.current < s.storage {
                consider((s.storage - s.current) / n, EventKind::Full(r));
            }
        }
        best
    }

    /// Move `dt` seconds forward, exactly (from event to event inside `dt`). Returns the activities that
    /// completed a round during the step, in order; a completed construction stops drawing resources
    /// and stays until removed.
    pub fn advance(&mut self, dt: f64) -> Vec<ActivityId> {
        let mut done = Vec::new();
        self.advance_into(dt, &mut done);
        done
    }

    /// [`Economy::advance`] appending the completions to `done` (no allocation in the hot loop).
    /// Returns the income in force at the start (what [`Economy::flows`] said before the step).
    pub fn advance_into(&mut self, dt: f64, done: &mut Vec<ActivityId>) -> Res {
        let mut flows = std::mem::take(&mut self.scratch);
        let mut left = dt;
        let mut start_income = None;
        while left > 0.0 {
            self.flows_into(&mut flows);
            start_income.get_or_insert(flows.income);
            match self.next_event_with(&flows) {
                Some((t, kind)) if t <= left => {
                    self.move_linear(t, &flows);
                    left -= t;
                    self.settle(kind, done);
                }
                _ => {
                    self.move_linear(left, &flows);
                    left = 0.0;
                }
            }
        }
        self.scratch = flows;
        start_income.unwrap_or_else(|| self.flows().income)
    }

    /// Jump to the next event (if any within `max_dt`), returning the time jumped. For event-driven
    /// runners: piecewise-constant rates make the jump exact. Returns infinity (and changes nothing)
    /// when no event will ever come and `max_dt` is infinite.
    pub fn advance_to_next_event(&mut self, max_dt: f64, done: &mut Vec<ActivityId>) -> f64 {
        let mut flows = std::mem::take(&mut self.scratch);
        self.flows_into(&mut flows);
        let step = match self.next_event_with(&flows) {
            Some((t, kind)) if t <= max_dt => {
                self.move_linear(t, &flows);
                self.settle(kind, done);
                t
            }
            // Nothing will ever happen: an infinite jump is reported, the state stays.
            _ if max_dt.is_infinite() => f64::INFINITY,
            _ => {
                self.move_linear(max_dt, &flows);
                max_dt
            }
        };
        self.scratch = flows;
        step
    }

    /// Apply an event reached exactly: snap the value that defines it.
    fn settle(&mut self, kind: EventKind, done: &mut Vec<ActivityId>) {
        match kind {
            EventKind::Completion(id) => {
                if let Some(a) = self.activity_mut(id) {
                    a.completed += 1;
                    a.progress = if a.repeat { 0.0 } else { 1.0 };
                }
                done.push(id);
            }
            EventKind::Empty(r) => self.stock_mut(r).current = 0.0,
            EventKind::Full(r) => {
                let s = self.stock_mut(r);
                s.current = s.storage;
            }
            EventKind::ConversionFloor => {
                self.energy.current = self.conversion_floor * self.energy.storage;
            }
        }
    }

    fn move_linear(&mut self, t: f64, flows: &Flows) {
        if t <= 0.0 {
            return;
        }
        self.time += t;
        let net = flows.net();
        for r in Resource::ALL {
            let n = net.get(r);
            let s = self.stock_mut(r);
            let mut c = s.current + n * t;
            let mut lost = 0.0;
            if c > s.storage - EPS {
                lost = (c - s.storage).max(0.0);
                c = s.storage;
            }
            if c < EPS {
                c = 0.0;
            }
            s.current = c;
            match r {
                Resource::Metal => self.wasted.metal += lost,
                Resource::Energy => self.wasted.energy += lost,
            }
        }
        for (a, s) in self.activities.iter_mut().zip(&flows.speed) {
            if a.work_rate > 0.0 && !a.is_done() {
                a.progress = (a.progress + a.work_rate * s * t).min(1.0);
            }
        }
    }

    /// One resource as the `Game` interface reports it.
    pub fn resource_state(&self, r: Resource) -> ResourceState {
        self.resource_state_with(r, &self.flows())
    }

    pub fn resource_state_with(&self, r: Resource, flows: &Flows) -> ResourceState {
        let s = self.stock(r);
        ResourceState {
            current: s.current as f32,
            income: flows.income.get(r) as f32,
            usage: flows.usage.get(r) as f32,
            storage: s.storage as f32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An economy from (metal, energy) pairs: start stock, storage, income.
    fn economy(start: (f64, f64), storage: (f64, f64), income: (f64, f64)) -> Economy {
        let res = |(metal, energy)| Res::new(metal, energy);
        Economy::new(res(start), res(storage), res(income))
    }

    /// `count` extractors: 2 M/s each for 3 E/s of upkeep.
    fn extractors(count: u32) -> EconomyActivity {
        EconomyActivity::upkeep(Res::new(0.0, 3.0), Res::new(2.0, 0.0), count)
    }

    /// A kbot lab (650 M, `energy` E, 6500 work) built by a construction kbot (workertime 80).
    fn lab_construction(energy: f64) -> EconomyActivity {
        EconomyActivity::construction(Res::new(650.0, energy), 6500.0, 80.0)
    }

    /// `count` BA metal makers: 60 E/s into 1 M/s each, on spare energy only.
    fn makers(count: u32) -> EconomyActivity {
        let n = f64::from(count);
        EconomyActivity::conversion(Res::new(0.0, 60.0 * n), Res::new(n, 0.0), count)
    }

    #[test]
    fn converters_draw_only_the_energy_above_the_floor() {
        // 1000 E of 1000 stored, 100 E/s in, two makers wanting 120 E/s, the floor at 75%.
        let mut e =
            economy((0.0, 1000.0), (1000.0, 1000.0), (0.0, 100.0)).with_conversion_floor(0.75);
        e.add_activity(makers(2));
        // Above the floor they run at full speed and the store drains 20 E/s to it.
        let f = e.flows();
        assert_eq!(f.speed, vec![1.0]);
        assert!((f.income.metal - 2.0).abs() < 1e-12);
        let (t, k) = e.next_event().unwrap();
        assert_eq!(k, EventKind::ConversionFloor);
        assert!((t - 12.5).abs() < 1e-9);
        // At the floor they convert what is spare (100 of 120 E/s) and the store stays there.
        e.advance(60.0);
        assert!((e.energy.current - 750.0).abs() < 1e-6);
        let f = e.flows();
        assert!((f.speed[0] - 100.0 / 120.0).abs() < 1e-9);
        assert!(f.net().energy.abs() < 1e-9);
        // Metal: 2 M/s for 12.5 s, then 5/3 M/s.
        assert!((e.metal.current - (25.0 + 47.5 * 100.0 / 60.0)).abs() < 1e-6);
        // Another consumer takes the spare energy: they stop, and only it drains the store.
        e.add_activity(EconomyActivity::upkeep(Res::new(0.0, 150.0), Res::ZERO, 1));
        let f = e.flows();
        assert_eq!(f.speed[0], 0.0);
        assert!((f.net().energy + 50.0).abs() < 1e-9);
        e.advance(5.0);
        assert!((e.energy.current - 500.0).abs() < 1e-6);
        // Below the floor with energy to spare again, they wait until the store is back at it.
        e.remove_activity(e.activities().last().unwrap().0);
        let f = e.flows();
        assert_eq!(f.speed[0], 0.0);
        let (t, k) = e.next_event().unwrap();
        assert_eq!(k, EventKind::ConversionFloor);
        assert!((t - 2.5).abs() < 1e-9);
    }

    #[test]
    fn without_a_floor_converters_share_a_shortage_like_any_upkeep() {
        let mut e = economy((0.0, 0.0), (1000.0, 1000.0), (0.0, 60.0));
        e.add_activity(makers(2));
        let f = e.flows();
        assert!((f.ratio.energy - 0.5).abs() < 1e-12);
        assert!((f.income.metal - 1.0).abs() < 1e-12);
    }

    #[test]
    fn construction_draws_cost_times_workertime_over_buildtime() {
        // A lab (650 M, 1200 E, 6500 work) by a construction kbot (workertime 80): 8 M/s, 14.77 E/s, 81.25 s.
        let mut e = economy((1000.0, 1000.0), (1000.0, 1000.0), (0.0, 25.0));
        let id = e.add_activity(lab_construction(1200.0));
        let f = e.flows();
        assert!((f.usage.metal - 8.0).abs() < 1e-12);
        assert!((f.usage.energy - 1200.0 * 80.0 / 6500.0).abs() < 1e-12);
        let (t, k) = e.next_event().unwrap();
        assert_eq!(k, EventKind::Completion(id));
        assert!((t - 81.25).abs() < 1e-9);
        let done = e.advance(100.0);
        assert_eq!(done, vec![id]);
        assert!((e.metal.current - 350.0).abs() < 1e-9);
        // Energy: 25 E/s in, 14.8 E/s out; the stock stays at its cap and the surplus is lost.
        assert_eq!(e.energy.current, 1000.0);
        assert!((e.wasted.energy - (25.0 * 100.0 - 1200.0)).abs() < 1e-6);
    }

    #[test]
    fn shortage_slows_all_consumers_by_the_same_ratio() {
        // No stock, 2 M/s income, two constructions wanting 8 M/s each: ratio 2/16, both run at 1/8.
        let mut e = Economy::new(Res::ZERO, Res::new(1000.0, 1000.0), Res::new(2.0, 0.0));
        e.add_activity(lab_construction(0.0));
        e.add_activity(lab_construction(0.0));
        let f = e.flows();
        assert!((f.ratio.metal - 0.125).abs() < 1e-12);
        assert_eq!(f.speed, vec![0.125, 0.125]);
        assert!((f.usage.metal - 2.0).abs() < 1e-12);
        // 81.25 s at full speed become 650 s.
        let (t, _) = e.next_event().unwrap();
        assert!((t - 650.0).abs() < 1e-9);
    }

    #[test]
    fn extractor_short_of_energy_makes_less_metal() {
        // Extractor: 2 M/s output, 3 E/s upkeep; energy income 1.5 E/s and empty: half speed.
        let mut e = Economy::new(Res::ZERO, Res::new(100.0, 100.0), Res::new(0.0, 1.5));
        e.add_activity(extractors(1));
        let f = e.flows();
        assert!((f.ratio.energy - 0.5).abs() < 1e-12);
        assert!((f.income.metal - 1.0).abs() < 1e-12);
        assert_eq!(f.net().energy, 0.0);
        e.advance(10.0);
        assert!((e.metal.current - 10.0).abs() < 1e-9);
        assert_eq!(e.energy.current, 0.0);
    }

    #[test]
    fn storage_caps_the_stock_and_income_beyond_is_lost() {
        let mut e = economy((900.0, 0.0), (1000.0, 1000.0), (10.0, 0.0));
        let (t, k) = e.next_event().unwrap();
        assert_eq!(k, EventKind::Full(Resource::Metal));
        assert!((t - 10.0).abs() < 1e-12);
        e.advance(25.0);
        assert_eq!(e.metal.current, 1000.0);
        assert!((e.wasted.metal - 150.0).abs() < 1e-9);
    }

    #[test]
    fn running_empty_is_an_event_and_shortage_starts_there() {
        // 100 M in stock, 8 M/s wanted, 2 M/s income: empty after 100/6 s, then ratio 1/4.
        let mut e = economy((100.0, 1000.0), (1000.0, 1000.0), (2.0, 0.0));
        e.add_activity(lab_construction(0.0));
        let (t, k) = e.next_event().unwrap();
        assert_eq!(k, EventKind::Empty(Resource::Metal));
        assert!((t - 100.0 / 6.0).abs() < 1e-12);
        let mut done = Vec::new();
        e.advance_to_next_event(f64::INFINITY, &mut done);
        assert_eq!(e.metal.current, 0.0);
        assert!((e.flows().ratio.metal - 0.25).abs() < 1e-12);
        // Remaining work: 1 - (100/6)/81.25 at 1/4 speed.
        let left = 1.0 - (100.0 / 6.0) / 81.25;
        let (t2, _) = e.next_event().unwrap();
        assert!((t2 - left * 81.25 * 4.0).abs() < 1e-9);
    }

    #[test]
    fn frames_and_event_jumps_agree() {
        // An extractor by a construction kbot, light kbots from a lab.
        let extractor_build = EconomyActivity::construction(Res::new(53.0, 560.0), 1800.0, 80.0);
        let kbots = EconomyActivity::production(Res::new(47.0, 938.0), 1420.0, 100.0);
        let build = |e: &mut Economy| {
            e.add_activity(lab_construction(1200.0));
            e.add_activity(extractor_build.clone());
            e.add_activity(kbots.clone());
            e.add_activity(extractors(2));
        };
        let mut a = economy((300.0, 500.0), (1000.0, 1000.0), (1.5, 25.0));
        let mut b = a.clone();
        build(&mut a);
        build(&mut b);
        for _ in 0..(30 * 400) {
            a.advance(1.0 / 30.0);
        }
        let mut done = Vec::new();
        let mut t = 0.0;
        while t < 400.0 - 1e-9 {
            t += b.advance_to_next_event(400.0 - t, &mut done);
        }
        assert!((a.time - b.time).abs() < 1e-6);
        assert!(
            (a.metal.current - b.metal.current).abs() < 1e-6,
            "{} {}",
            a.metal.current,
            b.metal.current
        );
        assert!((a.energy.current - b.energy.current).abs() < 1e-6);
        let pa: Vec<_> = a
            .activities()
            .map(|(_, x)| (x.completed, x.progress))
            .collect();
        let pb: Vec<_> = b
            .activities()
            .map(|(_, x)| (x.completed, x.progress))
            .collect();
        for (x, y) in pa.iter().zip(&pb) {
            assert_eq!(x.0, y.0);
            assert!((x.1 - y.1).abs() < 1e-6);
        }
    }
}
