//! Ch. 4: identical builders sharing one table.

#[derive(clap::Args, Debug, Clone)]
pub struct Ch4Args {}

pub fn run(_args: &Ch4Args) -> anyhow::Result<()> {
    anyhow::bail!("experiment ch4 is being written")
}
