//! The command line's defaults are the library's.

use super::{experiment, harness};
use clap::Parser;

#[derive(Parser)]
struct Cli<T: clap::Args> {
    #[command(flatten)]
    args: T,
}

fn parse<T: clap::Args>(args: &[&str]) -> T {
    Cli::<T>::try_parse_from(std::iter::once("braiin").chain(args.iter().copied()))
        .unwrap()
        .args
}

#[test]
fn match_defaults_are_the_options_defaults() {
    let options: braiin_harness::MatchOptions =
        parse::<harness::MatchArgs>(&["--ai", "NullAI"]).into();
    let expected = braiin_harness::MatchOptions {
        ais: vec!["NullAI".parse().unwrap()],
        ..Default::default()
    };
    assert_eq!(format!("{options:?}"), format!("{expected:?}"));
}

#[test]
fn experiment_defaults_are_the_options_defaults() {
    let ch3: braiin_experiments::ch3::Ch3Options = parse::<experiment::Ch3Args>(&[]).into();
    let params = braiin_experiments::ch3::Ch3Params::default();
    assert_eq!(format!("{:?}", ch3.params), format!("{params:?}"));
    assert_eq!(ch3.algorithms, braiin_experiments::ch3::Algorithm::ALL);
    let ch4: braiin_experiments::ch4::Ch4Options = parse::<experiment::Ch4Args>(&[]).into();
    let params = braiin_experiments::ch4::Ch4Params::default();
    assert_eq!(format!("{:?}", ch4.params), format!("{params:?}"));
    let ch5: braiin_experiments::ch5::Ch5Options = parse::<experiment::Ch5Args>(&[]).into();
    let expected = braiin_experiments::ch5::Ch5Options::default();
    assert_eq!(format!("{ch5:?}"), format!("{expected:?}"));
}

#[test]
fn ai_options_reach_the_options() {
    let options: braiin_harness::MatchOptions = parse::<harness::MatchArgs>(&[
        "--ai",
        "BrAIIn",
        "--ai",
        "KAIK",
        "--ai-option",
        "0:learning=false",
    ])
    .into();
    let option = &options.ai_options[0];
    assert_eq!((option.team, option.key.as_str()), (Some(0), "learning"));
}
