//! `braiin policy`: one greedy episode of a learnt builders table, drawn as each builder's actions over
//! time (Fig. 4.12-4.18): a row per builder, a block per action whose width is its duration, labelled
//! S (solar), M (metal extractor) or L (lab); gaps are idle time. An HTML page with inline SVG.

use crate::ch4::{EpisodeOutcome, Termination};
use anyhow::{Context, Result};
use braiin_learn::persist;
use braiin_sim::scenario::{Build, Scenario};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone)]
pub struct PolicyOptions {
    /// A builders table (from `braiin train`, `braiin experiment ch4 --save-tables`, or the AI).
    pub table: PathBuf,
    /// Builders in the episode (default: the table's own count).
    pub builders: Option<usize>,
    /// Task termination of the episode.
    pub termination: Termination,
    /// Scenario file (TOML or JSON) overriding the built-in ch. 4 scenario.
    pub scenario: Option<PathBuf>,
    /// The HTML page to write.
    pub out: PathBuf,
}

pub fn run(args: &PolicyOptions) -> Result<()> {
    let saved = persist::load_unchecked(&args.table)
        .with_context(|| format!("reading {}", args.table.display()))?;
    saved
        .check_consistent()
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.table.display()))?;
    let base = Scenario::ch4(2);
    let scenario = match &args.scenario {
        Some(p) => Scenario::load(p, &base)?,
        None => base,
    };
    let (outcome, n) =
        crate::tables::greedy_episode(&saved, &scenario, args.builders, args.termination)?;
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let title = format!(
        "{}: {n} builders, {}",
        args.table.display(),
        args.termination.label()
    );
    write_page(&args.out, &title, &outcome, n, scenario.goal_labs)?;
    println!(
        "greedy episode: {} actions, goal of {} labs after {:.1} s; wrote {}",
        outcome.actions.len(),
        scenario.goal_labs,
        outcome.goal_time,
        args.out.display()
    );
    Ok(())
}

fn color(b: Build) -> &'static str {
    match b {
        Build::MetalExtractor => "#b0b7c3",
        Build::Solar => "#f2d04b",
        Build::Lab => "#5b8fd6",
    }
}

/// The SVG of an episode's actions.
pub fn svg(outcome: &EpisodeOutcome, builders: usize) -> String {
    let end = outcome
        .actions
        .iter()
        .map(|a| a.end)
        .fold(0.0, f64::max)
        .max(outcome.goal_time.min(1e9))
        .max(1.0);
    let (left, width, row, top) = (90.0, 1000.0, 30.0, 20.0);
    let scale = width / end;
    let height = top + row * builders as f64 + 40.0;
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{height}" font-family="sans-serif" font-size="12">"#,
        w = left + width + 20.0
    );
    for b in 0..builders {
        let y = top + row * b as f64;
        let _ = write!(
            s,
            r#"<text x="4" y="{}">builder {}</text>"#,
            y + row * 0.6,
            b + 1
        );
        let _ = write!(
            s,
            r##"<line x1="{left}" y1="{y2}" x2="{x2}" y2="{y2}" stroke="#ddd"/>"##,
            y2 = y + row - 2.0,
            x2 = left + width
        );
    }
    for a in &outcome.actions {
        let x = left + a.start * scale;
        let w = ((a.end - a.start) * scale).max(0.5);
        let y = top + row * a.builder as f64 + 2.0;
        let _ = write!(
            s,
            r##"<rect class="action" x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h}" fill="{c}" stroke="#333" stroke-width="0.5"><title>{name}: {t0:.1}-{t1:.1} s</title></rect>"##,
            h = row - 6.0,
            c = color(a.build),
            name = a.build.name(),
            t0 = a.start,
            t1 = a.end
        );
        if w >= 9.0 {
            let _ = write!(
                s,
                r#"<text x="{:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
                x + w / 2.0,
                y + row * 0.5,
                a.build.letter()
            );
        }
    }
    // Time axis.
    let axis_y = top + row * builders as f64 + 4.0;
    let tick = nice_tick(end);
    let mut t = 0.0;
    while t <= end + 1e-9 {
        let x = left + t * scale;
        let _ = write!(
            s,
            r##"<line x1="{x:.2}" y1="{axis_y}" x2="{x:.2}" y2="{}" stroke="#333"/>"##,
            axis_y + 5.0
        );
        let _ = write!(
            s,
            r#"<text x="{x:.2}" y="{}" text-anchor="middle">{t:.0}</text>"#,
            axis_y + 18.0
        );
        t += tick;
    }
    let _ = write!(
        s,
        r#"<text x="{}" y="{}" text-anchor="end">game seconds</text>"#,
        left + width,
        axis_y + 34.0
    );
    if outcome.goal_time.is_finite() {
        let x = left + outcome.goal_time * scale;
        let _ = write!(
            s,
            r##"<line x1="{x:.2}" y1="{top}" x2="{x:.2}" y2="{axis_y}" stroke="#d62728" stroke-width="2"><title>goal reached at {:.1} s</title></line>"##,
            outcome.goal_time
        );
    }
    s.push_str("</svg>");
    s
}

fn nice_tick(end: f64) -> f64 {
    let raw = end / 10.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|&t| t >= raw)
        .unwrap_or(10.0 * p)
}

/// Writes the HTML page of an episode.
pub fn write_page(
    path: &Path,
    title: &str,
    outcome: &EpisodeOutcome,
    builders: usize,
    goal: usize,
) -> Result<()> {
    let count = |b: Build| outcome.actions.iter().filter(|a| a.build == b).count();
    let html = format!(
        r#"<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>brAIIn policy</title>
<style>body{{font-family:sans-serif;margin:2em}} .key span{{display:inline-block;width:1.2em;height:0.9em;margin:0 0.3em 0 1em;border:1px solid #333}}</style>
</head><body>
<h1>Greedy policy</h1>
<p>{title}</p>
<p>Goal: {goal} labs, reached after <b>{goal_time:.1} game seconds</b> (red line); team reward {reward:.1}.
Actions: {m} metal extractors (M), {s} solar collectors (S), {l} labs (L). Each block's width is the
action's duration; gaps are idle time.</p>
<p class="key"><span style="background:{cm}"></span>M metal extractor <span style="background:{cs}"></span>S solar collector <span style="background:{cl}"></span>L lab</p>
{svg}
</body></html>
"#,
        title = html_escape(title),
        goal_time = outcome.goal_time,
        reward = outcome.reward,
        m = count(Build::MetalExtractor),
        s = count(Build::Solar),
        l = count(Build::Lab),
        cm = color(Build::MetalExtractor),
        cs = color(Build::Solar),
        cl = color(Build::Lab),
        svg = svg(outcome, builders),
    );
    std::fs::write(path, html).with_context(|| format!("writing {}", path.display()))
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ch4::ActionSpan;

    #[test]
    fn blocks_have_widths_of_their_durations() {
        let o = EpisodeOutcome {
            reward: 1.0,
            goal_time: 100.0,
            labs: 1,
            decisions: 2,
            actions: vec![
                ActionSpan {
                    builder: 0,
                    build: Build::MetalExtractor,
                    start: 0.0,
                    end: 20.0,
                },
                ActionSpan {
                    builder: 1,
                    build: Build::Lab,
                    start: 10.0,
                    end: 100.0,
                },
            ],
        };
        let s = svg(&o, 2);
        assert_eq!(s.matches("class=\"action\"").count(), 2);
        // 1000 px for 100 s: the extractor is 200 px wide, the lab 900 px and starts at 90 + 100.
        assert!(s.contains(r#"x="90.00" y="22.00" width="200.00""#), "{s}");
        assert!(s.contains(r#"x="190.00" y="52.00" width="900.00""#), "{s}");
        assert!(s.contains(">M<") && s.contains(">L<"));
    }
}
