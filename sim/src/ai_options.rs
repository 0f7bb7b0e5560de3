//! `--ai-option` values, as `braiin match` and `braiin simulate` both take them: `KEY=VALUE` for
//! every team, `TEAM:KEY=VALUE` for one, a team's own value winning over one for every team
//! whatever the order.

/// One `--ai-option`: a key and value for one team, or for all when `team` is `None`.
#[derive(Clone, Debug, PartialEq)]
pub struct AiOption {
    pub team: Option<usize>,
    pub key: String,
    pub value: String,
}

/// Parses one `--ai-option`: `KEY=VALUE` for every team or `TEAM:KEY=VALUE` for one.
pub fn parse_ai_option(text: &str) -> Result<AiOption, String> {
    let (target, value) = text
        .split_once('=')
        .ok_or_else(|| format!("'{text}' is not KEY=VALUE or TEAM:KEY=VALUE"))?;
    let (team, key) = match target.split_once(':') {
        Some((team, key)) => {
            let team = team
                .parse()
                .map_err(|_| format!("'{team}' in '{text}' is not a team number"))?;
            (Some(team), key)
        }
        None => (None, target),
    };
    if key.is_empty() {
        return Err(format!("'{text}' has an empty option name"));
    }
    Ok(AiOption {
        team,
        key: key.to_string(),
        value: value.to_string(),
    })
}

/// The options `team` gets, in the order first given: those for every team, each replaced by the
/// team's own value for its key if there is one.
pub fn options_for_team(options: &[AiOption], team: usize) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    let general = options.iter().filter(|o| o.team.is_none());
    let own = options.iter().filter(|o| o.team == Some(team));
    for option in general.chain(own) {
        match out.iter_mut().find(|(k, _)| *k == option.key) {
            Some(slot) => slot.1 = option.value.clone(),
            None => out.push((option.key.clone(), option.value.clone())),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_teams_own_value_wins_whatever_the_order() {
        let options: Vec<AiOption> = [
            "1:builder_policy=rule",
            "builder_policy=learned",
            "learning=off",
            "pretrained=/tables/a:b.bin",
        ]
        .into_iter()
        .map(|o| parse_ai_option(o).unwrap())
        .collect();
        let pair = |k: &str, v: &str| (k.to_string(), v.to_string());
        assert_eq!(
            options_for_team(&options, 1),
            vec![
                pair("builder_policy", "rule"),
                pair("learning", "off"),
                pair("pretrained", "/tables/a:b.bin")
            ]
        );
        assert_eq!(
            options_for_team(&options, 0)[0],
            pair("builder_policy", "learned")
        );
    }
}
