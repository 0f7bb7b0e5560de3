//! The real engine: generated test game and map, installing the AI, and the match runner.

/// Arguments of `braiin match`.
#[derive(clap::Args, Debug)]
pub struct MatchArgs {}

pub fn run_match(_args: &MatchArgs) -> anyhow::Result<()> {
    anyhow::bail!("braiin match is not implemented yet")
}
