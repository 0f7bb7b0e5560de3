//! What plays one team: brAIIn, or any other player a host seats (the simulator's scripted
//! opponents), each seeing the game only through [`Game`] as an engine AI does.

use crate::ai::Ai;
use crate::game::{Event, Game};

/// Something that plays one team.
pub trait Player {
    /// A short name for summaries.
    fn name(&self) -> String;
    /// React to one event from the host.
    fn handle_event(&mut self, game: &mut dyn Game, event: &Event);
}

impl Player for Ai {
    fn name(&self) -> String {
        crate::SHORT_NAME.to_string()
    }

    fn handle_event(&mut self, game: &mut dyn Game, event: &Event) {
        Ai::handle_event(self, game, event);
    }
}
