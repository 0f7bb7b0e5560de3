//! `braiin policy` and `braiin qtable`: views of a learnt table.

use super::experiment::Termination;
use super::options_args;
use std::path::PathBuf;

options_args! {
    pub struct PolicyArgs => braiin_experiments::report::policy::PolicyOptions {
        /// A builders table (from `braiin train`, `braiin experiment ch4 --save-tables`, or the AI).
        #[arg(default_value = "out/train/builders.bin")]
        pub table: PathBuf,
        /// Builders in the episode (default: the table's own count).
        #[arg(long)]
        pub builders: Option<usize>,
        /// Task termination of the episode.
        #[arg(long, value_enum, default_value_t = Termination::Cont)]
        pub termination: Termination,
        /// Scenario file (TOML or JSON) overriding the built-in ch. 4 scenario.
        #[arg(long)]
        pub scenario: Option<PathBuf>,
        /// The HTML page to write.
        #[arg(long, default_value = "out/policy.html")]
        pub out: PathBuf,
    }
}

options_args! {
    pub struct QtableArgs => braiin_experiments::report::qtable::QtableOptions {
        /// The table file (`.bin`/`.postcard` or `.json`, as `braiin_learn::persist` writes them).
        #[arg(default_value = "out/train/builders.bin")]
        pub table: PathBuf,
        /// Only states whose variable (name or its start, case-insensitive) has this value index, e.g.
        /// `--where "metal stored=2" --where "energy gain=5"`.
        #[arg(long = "where", value_name = "VARIABLE=INDEX")]
        pub filters: Vec<String>,
        /// Only states whose greedy action is this one (mex, solar, lab, or an index).
        #[arg(long)]
        pub greedy: Option<String>,
        /// Only states with a learnt (non-zero) value.
        #[arg(long)]
        pub visited: bool,
        /// At most this many states (0: all).
        #[arg(long, default_value_t = 40)]
        pub limit: usize,
        /// Print JSON instead of a table.
        #[arg(long)]
        pub json: bool,
        /// Scenario file the table was learnt with (for the interval bounds of ch. 4 tables).
        #[arg(long)]
        pub scenario: Option<PathBuf>,
    }
}
