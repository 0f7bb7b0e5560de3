//! `braiin qtable`: shows a saved Q-table: each state's decoded variables, the action values and the
//! greedy action, with filters, as text or JSON.

use crate::tables::TableModel;
use anyhow::{Context, Result};
use braiin_ai::ai::builders::BuildAction;
use braiin_learn::persist;
use braiin_learn::{ConcurrencyEncoder, ConcurrencyState, Intervals, ProductEncoder};
use braiin_sim::scenario::{Build, Scenario};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, Clone)]
pub struct QtableOptions {
    /// The table file (`.bin`/`.postcard` or `.json`, as `braiin_learn::persist` writes them).
    pub table: PathBuf,
    /// Only states whose variable (name or its start, case-insensitive) has this value index, e.g.
    /// `--where "metal stored=2" --where "energy gain=5"`.
    pub filters: Vec<String>,
    /// Only states whose greedy action is this one (mex, solar, lab, or an index).
    pub greedy: Option<String>,
    /// Only states with a learnt (non-zero) value.
    pub visited: bool,
    /// At most this many states (0: all).
    pub limit: usize,
    /// Print JSON instead of a table.
    pub json: bool,
    /// Scenario file the table was learnt with (for the interval bounds of ch. 4 tables).
    pub scenario: Option<PathBuf>,
}

#[derive(Debug, Serialize)]
pub struct VariableValue {
    pub name: String,
    pub index: usize,
    /// What the index means (interval bounds, other builders' actions), when known.
    pub meaning: Option<String>,
}

#[derive(Debug, Serialize)]
pub struct StateRow {
    pub state: usize,
    pub variables: Vec<VariableValue>,
    pub values: Vec<f64>,
    pub greedy: String,
}

#[derive(Debug, Serialize)]
pub struct QtableView {
    pub state_space: String,
    pub states: usize,
    pub actions: Vec<String>,
    pub episodes: u64,
    pub visited_states: usize,
    pub matching_states: usize,
    pub rows: Vec<StateRow>,
}

/// How to explain each variable's index.
enum Meaning {
    Plain,
    Interval(Intervals),
    Others(ConcurrencyEncoder),
}

fn action_names(n: usize) -> Vec<String> {
    if n == Build::ALL.len() {
        Build::ALL.iter().map(|b| b.name().to_string()).collect()
    } else if n == BuildAction::ALL.len() {
        BuildAction::ALL
            .iter()
            .map(|b| b.name().to_string())
            .collect()
    } else {
        (0..n).map(|a| format!("a{a}")).collect()
    }
}

fn meanings(enc: &ProductEncoder, model: Option<&TableModel>) -> Vec<Meaning> {
    let n = enc.variables().len();
    let mut out: Vec<Meaning> = (0..n).map(|_| Meaning::Plain).collect();
    match model {
        Some(TableModel::Train(m)) if n == 5 => {
            let b = m.as_ref();
            out = vec![
                Meaning::Interval(b.metal_stored),
                Meaning::Interval(b.metal_gain),
                Meaning::Interval(b.energy_stored),
                Meaning::Interval(b.energy_gain),
                Meaning::Others(b.concurrency.clone()),
            ];
        }
        Some(TableModel::Economy(m)) if n == 5 => {
            out = m.intervals.iter().map(|i| Meaning::Interval(*i)).collect();
            out.push(Meaning::Others(m.concurrency.clone()));
        }
        _ => {}
    }
    out
}

fn explain(m: &Meaning, index: usize) -> Option<String> {
    let names = action_names(Build::ALL.len());
    match m {
        Meaning::Plain => None,
        Meaning::Interval(iv) => {
            let (a, b) = iv.bounds(index);
            let lo = if index == 0 {
                "-inf".to_string()
            } else {
                format!("{a}")
            };
            let hi = if index + 1 >= iv.count() {
                "inf".to_string()
            } else {
                format!("{b}")
            };
            Some(format!("[{lo}, {hi})"))
        }
        Meaning::Others(c) => match c.decode(index).ok()? {
            ConcurrencyState::Nothing => Some("(not seen)".into()),
            ConcurrencyState::Counts(v) => Some(
                v.iter()
                    .zip(&names)
                    .map(|(n, a)| format!("{a}:{n}"))
                    .collect::<Vec<_>>()
                    .join(" "),
            ),
            ConcurrencyState::Agents(v) => Some(
                v.iter()
                    .map(|o| match o {
                        None => "idle".to_string(),
                        Some(act) => {
                            let a = names.get(act.action).cloned().unwrap_or_default();
                            match act.interval {
                                Some(i) => format!("{a}@{i}"),
                                None => a,
                            }
                        }
                    })
                    .collect::<Vec<_>>()
                    .join(" "),
            ),
        },
    }
}

/// The view `args` asks for.
pub fn view(args: &QtableOptions) -> Result<QtableView> {
    let saved = persist::load_unchecked(&args.table)
        .with_context(|| format!("reading {}", args.table.display()))?;
    saved
        .check_consistent()
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.table.display()))?;
    let enc = ProductEncoder::from_description(&saved.encoder)?;
    let base = Scenario::ch4(2);
    let scenario = match &args.scenario {
        Some(p) => Scenario::load(p, &base)?,
        None => base,
    };
    let model = TableModel::from_description(&saved.encoder, &scenario)
        .ok()
        .map(|m| m.0);
    let means = meanings(&enc, model.as_ref());
    let table = &saved.table;
    let actions = action_names(table.action_count());
    let mut filters = Vec::new();
    for f in &args.filters {
        let (name, value) = f
            .split_once('=')
            .with_context(|| format!("--where {f}: expected VARIABLE=INDEX"))?;
        let value: usize = value
            .trim()
            .parse()
            .with_context(|| format!("--where {f}: the index must be a number"))?;
        let key = name.trim().to_lowercase();
        let pos = enc
            .variables()
            .iter()
            .position(|v| v.name.to_lowercase() == key)
            .or_else(|| {
                enc.variables()
                    .iter()
                    .position(|v| v.name.to_lowercase().starts_with(&key))
            })
            .with_context(|| {
                let names: Vec<&str> = enc.variables().iter().map(|v| v.name.as_str()).collect();
                format!(
                    "--where {f}: no variable '{name}' (variables: {})",
                    names.join(", ")
                )
            })?;
        if value >= enc.variables()[pos].size {
            anyhow::bail!(
                "--where {f}: index out of range 0..{}",
                enc.variables()[pos].size
            );
        }
        filters.push((pos, value));
    }
    let greedy_filter = match &args.greedy {
        None => None,
        Some(g) => Some(
            actions
                .iter()
                .position(|a| a.eq_ignore_ascii_case(g.trim()))
                .or_else(|| {
                    g.trim()
                        .parse::<usize>()
                        .ok()
                        .filter(|&i| i < actions.len())
                })
                .with_context(|| format!("--greedy {g}: not an action ({})", actions.join(", ")))?,
        ),
    };
    let visited = (0..table.state_count())
        .filter(|&s| table.row(s).iter().any(|&v| v != 0.0))
        .count();
    let mut rows = Vec::new();
    let mut matching = 0;
    let mut vals = vec![0; enc.variables().len()];
    for s in 0..table.state_count() {
        let row = table.row(s);
        if args.visited && row.iter().all(|&v| v == 0.0) {
            continue;
        }
        enc.decode_into(s, &mut vals)?;
        if filters.iter().any(|&(p, v)| vals[p] != v) {
            continue;
        }
        let g = table.greedy(s);
        if greedy_filter.is_some_and(|a| a != g) {
            continue;
        }
        matching += 1;
        if args.limit > 0 && rows.len() >= args.limit {
            continue;
        }
        rows.push(StateRow {
            state: s,
            variables: enc
                .variables()
                .iter()
                .zip(&vals)
                .zip(&means)
                .map(|((v, &i), m)| VariableValue {
                    name: v.name.clone(),
                    index: i,
                    meaning: explain(m, i),
                })
                .collect(),
            values: row.to_vec(),
            greedy: actions[g].clone(),
        });
    }
    Ok(QtableView {
        state_space: saved.encoder.name.clone(),
        states: table.state_count(),
        actions,
        episodes: saved.episodes,
        visited_states: visited,
        matching_states: matching,
        rows,
    })
}

pub fn run(args: &QtableOptions) -> Result<()> {
    let v = view(args)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!(
        "{}: {} states ({} visited), actions {}, {} episodes; {} states match, showing {}",
        v.state_space,
        v.states,
        v.visited_states,
        v.actions.join("/"),
        v.episodes,
        v.matching_states,
        v.rows.len()
    );
    for r in &v.rows {
        let vars: Vec<String> = r
            .variables
            .iter()
            .map(|x| match &x.meaning {
                Some(m) => format!("{}={} {}", x.name, x.index, m),
                None => format!("{}={}", x.name, x.index),
            })
            .collect();
        let values: Vec<String> = v
            .actions
            .iter()
            .zip(&r.values)
            .map(|(a, q)| format!("{a} {q:.3}"))
            .collect();
        println!(
            "#{:<7} {}\n         {}  -> {}",
            r.state,
            vars.join(", "),
            values.join("  "),
            r.greedy
        );
    }
    Ok(())
}
